#include "hil/logs/run_log_writer.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "hil/logs/summary.hpp"
#include "record_codec.hpp"

namespace hil::logs {

namespace {

using detail::Bytes;

constexpr std::size_t kMaxStr16 = 0xFFFF;

std::size_t schema_payload_bytes(const SchemaRecord& s) {
  return 2 + 2 + s.topic_name.size() + 2 + s.type_name.size() + 4 + s.definition.size();
}

std::size_t session_payload_bytes(const SessionRecord& s) { return 4 + 1 + 8 + 8 + 8 + 8 + 4 + 2 + s.label.size(); }

std::size_t index_payload_bytes(const IndexRecord& index) {
  return 4 + index.topics.size() * 42 + 8 + 4 + 4 + index.syncs.size() * 16;
}

std::string errno_text(int err) { return std::strerror(err); }

// Chunks must fit a record even stored uncompressed.
constexpr std::size_t kMaxChunkBytes = kMaxPayloadBytes - detail::kChunkPayloadHeaderBytes;

// Staged chunks are reserved for the usual buffer (the hot path must not allocate); a file
// that stalls for long may still need more.
std::size_t staged_reserve(const WriterConfig& c) {
  return std::min<std::size_t>(4096, c.max_buffer_bytes / std::max<std::size_t>(c.chunk_bytes, 1) + 16);
}

WriterConfig sanitized(WriterConfig c) {
  c.chunk_bytes = std::clamp<std::size_t>(c.chunk_bytes, 64, kMaxChunkBytes);
  c.zstd_level = std::clamp(c.zstd_level, 0, ZSTD_maxCLevel());
  return c;
}

}  // namespace

std::int64_t monotonic_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

RunLogWriter::RunLogWriter(WriterConfig config) : config_(sanitized(config)) {
  if (config_.zstd_level > 0) zstd_ = ZSTD_createCCtx();
}

RunLogWriter::~RunLogWriter() {
  close();
  ZSTD_freeCCtx(zstd_);
}

bool RunLogWriter::is_open() const {
  std::lock_guard lock(mutex_);
  return fd_ >= 0;
}

AppendInfo RunLogWriter::open(const std::string& path, const std::string& label, OpenMode mode) {
  if (is_open()) throw LogError("run log writer is already open on '" + path_ + "' (cannot open '" + path + "')");
  if (path.empty()) throw LogError("run log: empty file path");
  if (label.size() > kMaxStr16) throw LogError("run log '" + path + "': label longer than 65535 bytes");

  AppendInfo info;
  std::lock_guard io(io_mutex_);
  {
    std::lock_guard lock(mutex_);
    // Fresh state: a writer object may be reused for another file after close().
    buffer_.clear();
    chunked_ = zstd_ != nullptr;  // an append to a 1.0/1.1 file may turn it off
    buffer_.reserve(flush_threshold_bytes() + 4096);
    pending_.clear();
    topics_.clear();
    syncs_.clear();
    event_count_ = 0;
    session_id_ = 0;
    session_count_ = 0;
    max_source_time_ns_ = kNoTime;
    stats_ = WriterStats{};
    closing_ = false;
    path_ = path;
    staged_.clear();
    staged_.reserve(staged_reserve(config_));
    sealing_.clear();
    sealing_.reserve(staged_reserve(config_));
    sealing_raw_.clear();
    sealing_raw_.reserve(buffer_.capacity());  // buffer_ and sealing_raw_ swap at every flush
    open_file(path, mode);
    try {
      struct stat st {};
      if (::fstat(fd_, &st) != 0) throw LogError("cannot stat run log '" + path + "': " + errno_text(errno));
      const auto size = static_cast<std::uint64_t>(st.st_size);
      if (mode == OpenMode::kAppend && size > 0) {
        recover_for_append(size, label, info);
      } else {
        start_new_file(label, 0);
      }
    } catch (...) {
      ::close(fd_);
      fd_ = -1;
      throw;
    }
  }
  // The header and session start reach the file before open() returns.
  if (!write_out_io_locked()) {
    const int err = stats().last_errno;
    close_fd_io_locked();
    throw LogError("cannot write run log '" + path + "': " + errno_text(err));
  }
  if (config_.background_flush) {
    stop_flusher_ = false;
    flusher_ = std::thread(&RunLogWriter::flusher_loop, this);
  }
  return info;
}

void RunLogWriter::open_file(const std::string& path, OpenMode mode) {
  int flags = O_WRONLY | O_CREAT | O_CLOEXEC;
  if (mode == OpenMode::kCreateNew) flags |= O_EXCL;
  fd_ = ::open(path.c_str(), flags, 0644);
  if (fd_ < 0) {
    if (errno == EEXIST) {
      throw LogError("run log '" + path + "' already exists (open it to append or overwrite)");
    }
    throw LogError("cannot create run log '" + path + "': " + errno_text(errno));
  }
  // One writer per file: a second recorder must not interleave with (or truncate) a live one.
  // The kernel drops the lock when its holder dies, so a crashed recorder does not block.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) throw LogError("run log '" + path + "' is being written by another writer (locked)");
    throw LogError("cannot lock run log '" + path + "': " + errno_text(err));
  }
  // Truncate only once we hold the lock.
  if (mode == OpenMode::kOverwrite && ::ftruncate(fd_, 0) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw LogError("cannot truncate run log '" + path + "': " + errno_text(err));
  }
}

// Header, SESSION (new file) and SYNC into an empty file.
void RunLogWriter::start_new_file(const std::string& label, std::uint64_t truncated_bytes) {
  const detail::Bytes header = detail::encode_file_header(wall_now_ns(), label);
  detail::put_bytes(chunked_ ? pending_ : buffer_, header);
  buffer_file_offset_ = 0;
  pending_end_offset_ = header.size();
  start_session(SessionStart::kNew, label, truncated_bytes, 0);
}

// Append after a restart: scan what is there, cut the partial tail (or the old INDEX and
// trailer) so the file stays a clean sequence of records, then start a new session that
// re-emits every known schema. Nothing intact is ever cut: the tail after the last intact
// record holds no record a reader could recover.
void RunLogWriter::recover_for_append(std::uint64_t file_size, const std::string& label, AppendInfo& info) {
  LogSummary prior;
  try {
    prior = summarize_run_log(path_, 0);
  } catch (const LogError& e) {
    throw LogError(std::string("cannot append: ") + e.what());
  }
  // Nothing intact, not even the header (e.g. a file cut inside it): start it again, as
  // records behind a header that short would be read as its version field.
  const bool restart = prior.read.header_damaged && prior.read.records == 0;
  const std::uint64_t cut = restart ? 0 : prior.end_of_records_offset;
  if (::ftruncate(fd_, static_cast<off_t>(cut)) != 0 || ::lseek(fd_, static_cast<off_t>(cut), SEEK_SET) < 0) {
    throw LogError("cannot truncate run log '" + path_ + "' for appending: " + errno_text(errno));
  }
  if (restart) {
    info.truncated_bytes = file_size;
    start_new_file(label, file_size);
    return;
  }
  buffer_file_offset_ = cut;
  pending_end_offset_ = cut;
  // Chunks only where a reader of the file's version expects them.
  chunked_ = chunked_ && !prior.read.header_damaged && prior.header.version_minor >= 2;

  std::uint16_t max_id = 0;
  for (const TopicSummary& t : prior.topics) max_id = std::max(max_id, t.topic_id);
  if (!prior.topics.empty()) topics_.resize(static_cast<std::size_t>(max_id) + 1);
  for (const TopicSummary& t : prior.topics) {
    TopicState& state = topics_[t.topic_id];
    state.defined = t.schema_seen;
    state.schema = SchemaRecord{t.topic_id, t.name, t.type_name, t.definition};
    state.totals = TopicIndexEntry{
        t.topic_id, t.count, t.first_source_time_ns, t.last_source_time_ns, t.first_recv_time_ns, t.last_recv_time_ns};
  }
  event_count_ = prior.event_count;
  syncs_ = prior.syncs;
  max_source_time_ns_ = prior.max_source_time_ns;
  session_count_ = static_cast<std::uint32_t>(prior.sessions.size());
  std::uint32_t next_id = session_count_;
  for (const SessionSummary& s : prior.sessions) {
    if (s.start_seen) next_id = std::max(next_id, s.start.session_id + 1);
  }
  session_id_ = next_id;

  info.appended = true;
  info.previous_clean_close = prior.clean_close;
  info.truncated_bytes = prior.clean_close ? 0 : file_size - cut;
  info.previous_records = prior.read.records - prior.read.index_records;
  info.previous_damaged_regions = prior.read.damaged_region_count;
  info.session_id = session_id_;
  for (const AttachmentSummary& a : prior.attachments) info.attachments.push_back(a.name);
  start_session(prior.clean_close ? SessionStart::kAppendAfterCleanClose : SessionStart::kAppendAfterUncleanEnd, label,
                info.truncated_bytes, info.previous_records);
}

void RunLogWriter::start_session(SessionStart start, const std::string& label, std::uint64_t truncated_bytes,
                                 std::uint64_t previous_records) {
  session_records_ = 0;
  records_since_sync_ = 0;
  bytes_since_sync_ = 0;
  const SessionRecord session{session_id_,
                              start,
                              wall_now_ns(),
                              monotonic_now_ns(),
                              truncated_bytes,
                              previous_records,
                              static_cast<std::uint32_t>(::getpid()),
                              label};
  append_record_locked(RecordType::kSession, session_payload_bytes(session),
                       [&](Bytes& out) { detail::put_session_payload(out, session); });
  ++session_count_;
  emit_sync_locked(Clock::now());
  for (TopicState& topic : topics_) {
    if (topic.defined) emit_schema_locked(topic);
  }
}

template <typename PutPayload>
bool RunLogWriter::append_record_locked(RecordType type, std::size_t payload_bytes, PutPayload put_payload) {
  if (fd_ < 0 || closing_ || payload_bytes > kMaxPayloadBytes) {
    ++stats_.rejected_records;
    return false;
  }
  // In chunk mode only SESSION and INDEX stand alone: open() and close() write them, with
  // both locks held and nothing staged, straight behind what is sealed.
  const bool top_level = type == RecordType::kSession || type == RecordType::kIndex;
  if (chunked_ && !top_level) return stage_record_locked(type, payload_bytes, put_payload);
  const std::size_t record_bytes = payload_bytes + kRecordOverheadBytes;
  if (!chunked_ && !buffer_.empty() && buffer_.size() + record_bytes > config_.max_buffer_bytes) {
    ++stats_.dropped_records;  // the file has not been writable for a while
    return false;
  }
  detail::Bytes& out = chunked_ ? pending_ : buffer_;
  if (out.empty()) oldest_unflushed_ = Clock::now();
  const std::size_t start = detail::begin_record(out);
  put_payload(out);
  detail::end_record(out, start, type);
  if (chunked_) pending_end_offset_ += record_bytes;
  ++session_records_;
  ++records_since_sync_;
  bytes_since_sync_ += record_bytes;
  ++stats_.records_written;
  return true;
}

// Chunk mode: an inner record into the open chunk, or into a new one (with its SYNC
// marker counted) when it would overflow; a record too large for any chunk stands alone.
template <typename PutPayload>
bool RunLogWriter::stage_record_locked(RecordType type, std::size_t payload_bytes, PutPayload put_payload) {
  const std::size_t record_bytes = kInnerRecordHeaderBytes + payload_bytes;
  if (!buffer_.empty() && buffer_.size() + record_bytes > config_.max_buffer_bytes) {
    ++stats_.dropped_records;  // the file has not been writable for a while
    return false;
  }
  if (buffer_.empty()) oldest_unflushed_ = Clock::now();
  const bool plain = record_bytes > config_.chunk_bytes;
  if (plain || staged_.empty() || staged_.back().plain ||
      buffer_.size() - staged_.back().begin + record_bytes > config_.chunk_bytes) {
    start_chunk_locked(plain);
  }
  const std::size_t start = detail::begin_inner_record(buffer_, type);
  put_payload(buffer_);
  detail::end_inner_record(buffer_, start);
  ++staged_.back().records;
  ++session_records_;
  ++stats_.records_written;
  return true;
}

void RunLogWriter::start_chunk_locked(bool plain) {
  StagedChunk chunk;
  chunk.begin = buffer_.size();
  chunk.plain = plain;
  if (!plain) {
    chunk.sync = SyncRecord{session_id_, session_records_, max_source_time_ns_, wall_now_ns()};
    ++session_records_;  // the SYNC sealed in front of the chunk is one of the session's records
    ++stats_.records_written;
    ++stats_.sync_markers;
  }
  staged_.push_back(chunk);
}

void RunLogWriter::emit_sync_locked(Clock::time_point now) {
  if (chunked_) return;  // every chunk brings its own SYNC marker
  const SyncRecord sync{session_id_, session_records_, max_source_time_ns_, wall_now_ns()};
  const std::uint64_t offset = buffer_file_offset_ + buffer_.size();
  if (append_record_locked(RecordType::kSync, detail::kSyncPayloadBytes,
                           [&](Bytes& out) { detail::put_sync_payload(out, sync); })) {
    syncs_.push_back({offset, max_source_time_ns_});
    ++stats_.sync_markers;
  }
  records_since_sync_ = 0;
  bytes_since_sync_ = 0;
  last_sync_ = now;
}

void RunLogWriter::maybe_sync_locked(Clock::time_point now) {
  if (chunked_ || records_since_sync_ == 0) return;
  if (bytes_since_sync_ >= config_.sync_interval_bytes || now - last_sync_ >= config_.sync_interval) {
    emit_sync_locked(now);
  }
}

void RunLogWriter::emit_schema_locked(TopicState& topic) {
  topic.schema_in_session = append_record_locked(RecordType::kSchema, schema_payload_bytes(topic.schema),
                                                 [&](Bytes& out) { detail::put_schema_payload(out, topic.schema); });
}

std::uint16_t RunLogWriter::add_topic(std::string_view topic_name, std::string_view type_name, std::string_view definition) {
  std::lock_guard lock(mutex_);
  const SchemaRecord probe{0, std::string(topic_name), std::string(type_name), std::string(definition)};
  if (fd_ < 0 || topic_name.size() > kMaxStr16 || type_name.size() > kMaxStr16 ||
      schema_payload_bytes(probe) > kMaxPayloadBytes) {
    ++stats_.rejected_records;
    return kInvalidTopicId;
  }
  for (TopicState& topic : topics_) {
    if (!topic.defined || topic.schema.topic_name != topic_name || topic.schema.type_name != type_name) continue;
    if (topic.schema.definition != definition) {
      topic.schema.definition = probe.definition;  // same type, new text: record the latest
      topic.schema_in_session = false;
    }
    if (!topic.schema_in_session) emit_schema_locked(topic);
    return topic.schema.topic_id;
  }
  if (topics_.size() >= kInvalidTopicId) {
    ++stats_.rejected_records;
    return kInvalidTopicId;
  }
  const auto id = static_cast<std::uint16_t>(topics_.size());
  TopicState topic;
  topic.defined = true;
  topic.schema = probe;
  topic.schema.topic_id = id;
  topic.totals.topic_id = id;
  topics_.push_back(std::move(topic));
  emit_schema_locked(topics_.back());
  return id;
}

bool RunLogWriter::write(std::uint16_t topic_id, std::int64_t recv_time_ns, std::int64_t source_time_ns, std::uint32_t seq,
                         std::span<const std::uint8_t> sample) {
  bool flush_now = false;
  bool wake_flusher = false;
  {
    std::lock_guard lock(mutex_);
    if (fd_ < 0 || topic_id >= topics_.size() || !topics_[topic_id].defined) {
      ++stats_.rejected_records;
      return false;
    }
    const auto now = Clock::now();
    maybe_sync_locked(now);
    const std::size_t size_before = buffer_.size();
    const bool ok = append_record_locked(RecordType::kData, detail::kDataPayloadHeaderBytes + sample.size(), [&](Bytes& out) {
      detail::put_data_payload(out, topic_id, recv_time_ns, source_time_ns, seq, sample);
    });
    if (!ok) return false;
    TopicIndexEntry& totals = topics_[topic_id].totals;
    ++totals.count;
    if (totals.first_source_time_ns == kNoTime) totals.first_source_time_ns = source_time_ns;
    if (totals.first_recv_time_ns == kNoTime) totals.first_recv_time_ns = recv_time_ns;
    totals.last_source_time_ns = source_time_ns;
    totals.last_recv_time_ns = recv_time_ns;
    if (max_source_time_ns_ == kNoTime || source_time_ns > max_source_time_ns_) max_source_time_ns_ = source_time_ns;
    flush_now = !config_.background_flush && flush_due_locked(now);
    wake_flusher = config_.background_flush && size_before < flush_threshold_bytes() && buffer_.size() >= flush_threshold_bytes();
  }
  after_append(flush_now, wake_flusher);
  return true;
}

bool RunLogWriter::attach(std::string_view name, std::string_view content) {
  bool flush_now = false;
  {
    std::lock_guard lock(mutex_);
    const std::size_t payload_bytes = 2 + name.size() + 4 + content.size();
    if (fd_ < 0 || name.size() > kMaxStr16 || payload_bytes > kMaxPayloadBytes) {
      ++stats_.rejected_records;
      return false;
    }
    const auto now = Clock::now();
    maybe_sync_locked(now);
    const bool ok = append_record_locked(RecordType::kAttachment, payload_bytes, [&](Bytes& out) {
      detail::put_attachment_payload(out, AttachmentRecord{std::string(name), std::string(content)});
    });
    if (!ok) return false;
    flush_now = !config_.background_flush && flush_due_locked(now);
  }
  // Rare and possibly large: the flusher takes it with the next batch.
  after_append(flush_now, config_.background_flush);
  return true;
}

bool RunLogWriter::write_event(std::int64_t recv_time_ns, std::int64_t source_time_ns, Severity severity,
                               std::string_view source_node, std::string_view text) {
  bool flush_now = false;
  bool wake_flusher = false;
  {
    std::lock_guard lock(mutex_);
    const std::size_t payload_bytes = 8 + 8 + 1 + 2 + source_node.size() + 4 + text.size();
    if (fd_ < 0 || source_node.size() > kMaxStr16) {
      ++stats_.rejected_records;
      return false;
    }
    const auto now = Clock::now();
    maybe_sync_locked(now);
    const std::size_t size_before = buffer_.size();
    const bool ok = append_record_locked(RecordType::kEvent, payload_bytes, [&](Bytes& out) {
      detail::put_event_payload(out,
                                EventRecord{recv_time_ns, source_time_ns, severity, std::string(source_node), std::string(text)});
    });
    if (!ok) return false;
    ++event_count_;
    flush_now = !config_.background_flush && flush_due_locked(now);
    wake_flusher = config_.background_flush && size_before < flush_threshold_bytes() && buffer_.size() >= flush_threshold_bytes();
  }
  after_append(flush_now, wake_flusher);
  return true;
}

bool RunLogWriter::flush_due_locked(Clock::time_point now) const {
  return !buffer_.empty() && (buffer_.size() >= flush_threshold_bytes() || now - oldest_unflushed_ >= config_.flush_interval);
}

// With chunks a flush seals the open chunk: at chunk_bytes, so chunks get the size chosen for
// compression (flush_interval still bounds their age, hence what a crash loses).
std::size_t RunLogWriter::flush_threshold_bytes() const { return chunked_ ? config_.chunk_bytes : config_.flush_bytes; }

// Outside the record lock: the I/O (no flusher thread) or the flusher's wake-up.
void RunLogWriter::after_append(bool flush_now, bool wake_flusher) {
  if (flush_now) flush();
  if (wake_flusher) flusher_cv_.notify_one();
}

bool RunLogWriter::flush() {
  std::lock_guard io(io_mutex_);
  return write_out_io_locked();
}

// Moves the buffer to pending_ (O(1) swap under the record lock; in chunk mode compressed
// after it) and writes pending_ with only io_mutex_ held, so writers keep appending meanwhile.
bool RunLogWriter::write_out_io_locked() {
  int fd = -1;
  {
    std::lock_guard lock(mutex_);
    fd = fd_;
    if (fd < 0) return false;
    if (chunked_) {
      // Swaps only (the capacities go back and forth): compressing happens after the lock.
      sealing_raw_.swap(buffer_);
      sealing_.swap(staged_);
    } else {
      buffer_file_offset_ += buffer_.size();
      if (pending_.empty()) {
        pending_.swap(buffer_);  // buffer_ gets pending_'s capacity back: no allocation
      } else {
        pending_.insert(pending_.end(), buffer_.begin(), buffer_.end());
        buffer_.clear();
      }
    }
  }
  if (chunked_) seal_chunks_io_locked();
  return write_pending_io_locked(fd);
}

// The staged chunks into pending_: SYNC + CHUNK each (a plain record framed alone).
void RunLogWriter::seal_chunks_io_locked() {
  std::uint64_t raw_bytes = 0;
  sealed_chunk_bytes_ = 0;
  for (std::size_t k = 0; k < sealing_.size(); ++k) {
    const std::size_t end = k + 1 < sealing_.size() ? sealing_[k + 1].begin : sealing_raw_.size();
    const std::span<const std::uint8_t> raw(sealing_raw_.data() + sealing_[k].begin, end - sealing_[k].begin);
    if (!sealing_[k].plain) raw_bytes += raw.size();
    seal_one_io_locked(sealing_[k], raw);
  }
  {
    std::lock_guard lock(mutex_);
    syncs_.insert(syncs_.end(), sealed_syncs_.begin(), sealed_syncs_.end());
    stats_.chunk_raw_bytes += raw_bytes;
    stats_.chunk_record_bytes += sealed_chunk_bytes_;
    stats_.chunks += sealed_syncs_.size();
  }
  sealed_syncs_.clear();
  sealing_.clear();
  sealing_raw_.clear();
}

void RunLogWriter::seal_one_io_locked(const StagedChunk& chunk, std::span<const std::uint8_t> raw) {
  const std::size_t before = pending_.size();
  if (chunk.plain) {  // one inner record: its type and payload, framed as in 1.1
    const std::size_t start = detail::begin_record(pending_);
    detail::put_bytes(pending_, raw.subspan(kInnerRecordHeaderBytes));
    detail::end_record(pending_, start, static_cast<RecordType>(raw[0]));
    pending_end_offset_ += pending_.size() - before;
    return;
  }
  sealed_syncs_.push_back({pending_end_offset_, chunk.sync.max_source_time_ns});
  std::size_t start = detail::begin_record(pending_);
  detail::put_sync_payload(pending_, chunk.sync);
  detail::end_record(pending_, start, RecordType::kSync);

  start = detail::begin_record(pending_);
  detail::ChunkHeader header{kChunkZstd, chunk.records, static_cast<std::uint32_t>(raw.size()),
                             detail::crc32_of(raw.data(), raw.size())};
  const std::size_t at = pending_.size();
  detail::put_chunk_header(pending_, header);
  const std::size_t bound = ZSTD_compressBound(raw.size());
  pending_.resize(at + detail::kChunkPayloadHeaderBytes + bound);
  const std::size_t n = ZSTD_compressCCtx(zstd_, pending_.data() + at + detail::kChunkPayloadHeaderBytes, bound, raw.data(),
                                          raw.size(), config_.zstd_level);
  if (ZSTD_isError(n) || n >= raw.size()) {  // stored as it is: never larger than the records
    pending_.resize(at);
    header.codec = kChunkStored;
    detail::put_chunk_header(pending_, header);
    detail::put_bytes(pending_, raw);
  } else {
    pending_.resize(at + detail::kChunkPayloadHeaderBytes + n);
  }
  detail::end_record(pending_, start, RecordType::kChunk);
  sealed_chunk_bytes_ += pending_.size() - start;
  pending_end_offset_ += pending_.size() - before;
}

// Writes pending_ with only io_mutex_ held. On an error the unwritten rest stays in
// pending_ and goes first next time: the file remains a gapless byte sequence.
bool RunLogWriter::write_pending_io_locked(int fd) {
  if (pending_.empty()) return true;
  std::size_t done = 0;
  int err = 0;
  while (done < pending_.size()) {
    const ssize_t r = ::write(fd, pending_.data() + done, pending_.size() - done);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      err = r < 0 ? errno : EIO;
      break;
    }
    done += static_cast<std::size_t>(r);
  }
  if (err == 0 && config_.fsync_on_flush && ::fdatasync(fd) != 0) err = errno;
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(done));
  std::lock_guard lock(mutex_);
  stats_.bytes_written += done;
  if (err != 0) {
    ++stats_.io_errors;
    stats_.last_errno = err;
    return false;
  }
  ++stats_.flushes;
  return true;
}

IndexRecord RunLogWriter::build_index_locked() const {
  IndexRecord index;
  for (const TopicState& topic : topics_) {
    if (topic.defined || topic.totals.count > 0) index.topics.push_back(topic.totals);
  }
  index.event_count = event_count_;
  index.session_count = session_count_;
  index.syncs = syncs_;
  // An index must fit one record: thin the sync list (it is only a seek aid) if needed.
  while (index_payload_bytes(index) > kMaxPayloadBytes && !index.syncs.empty()) {
    std::vector<SyncIndexEntry> every_other;
    for (std::size_t k = 0; k < index.syncs.size(); k += 2) every_other.push_back(index.syncs[k]);
    index.syncs = std::move(every_other);
  }
  return index;
}

bool RunLogWriter::close() {
  stop_flusher();
  std::lock_guard io(io_mutex_);
  if (!is_open()) return true;
  bool ok = write_out_io_locked();
  {
    std::lock_guard lock(mutex_);
    const IndexRecord index = build_index_locked();
    const std::uint64_t index_offset = chunked_ ? pending_end_offset_ : buffer_file_offset_ + buffer_.size();
    const std::size_t index_bytes = index_payload_bytes(index);
    ok = ok && append_record_locked(RecordType::kIndex, index_bytes, [&](Bytes& out) { detail::put_index_payload(out, index); });
    if (ok) {
      detail::put_bytes(chunked_ ? pending_ : buffer_,
                        detail::encode_trailer(index_offset, static_cast<std::uint32_t>(index_bytes + kRecordOverheadBytes)));
    }
    closing_ = true;  // concurrent write()s are rejected from here on
  }
  ok = ok && write_out_io_locked();
  // A clean close is durable: the trailer is what tells readers the run ended normally.
  if (ok && config_.fsync_on_close && ::fdatasync(fd_) != 0) {
    std::lock_guard lock(mutex_);
    ++stats_.io_errors;
    stats_.last_errno = errno;
    ok = false;
  }
  close_fd_io_locked();
  return ok;
}

void RunLogWriter::close_fd_io_locked() {
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) ::close(fd_);  // also releases the flock
  fd_ = -1;
  buffer_.clear();
  pending_.clear();
}

WriterStats RunLogWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void RunLogWriter::flusher_loop() {
  std::unique_lock lock(mutex_);
  while (!stop_flusher_) {
    if (!flush_due_locked(Clock::now())) {
      if (buffer_.empty()) {
        flusher_cv_.wait_for(lock, config_.flush_interval);
      } else {
        flusher_cv_.wait_until(lock, oldest_unflushed_ + config_.flush_interval);
      }
      continue;
    }
    lock.unlock();
    bool ok = false;
    {
      std::lock_guard io(io_mutex_);
      ok = write_out_io_locked();
    }
    lock.lock();
    if (!ok && !stop_flusher_) flusher_cv_.wait_for(lock, config_.flush_interval);  // I/O failing: retry later
  }
}

void RunLogWriter::stop_flusher() {
  {
    std::lock_guard lock(mutex_);
    stop_flusher_ = true;
  }
  flusher_cv_.notify_all();
  if (flusher_.joinable()) flusher_.join();
}

}  // namespace hil::logs
