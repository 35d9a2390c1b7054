#include "hil/logs/run_log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "record_codec.hpp"

namespace hil::logs {

namespace {

using detail::RecordHeader;

// Positioned reads through one window buffer: no mmap, so a file truncated underneath us
// (an appender cutting a partial tail) reads as a shorter file instead of raising SIGBUS.
class FileWindow {
 public:
  FileWindow() = default;
  FileWindow(const FileWindow&) = delete;
  FileWindow& operator=(const FileWindow&) = delete;
  ~FileWindow() {
    if (fd_ >= 0) ::close(fd_);
  }

  // Returns 0 or an errno value.
  int open(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) return errno;
    struct stat st {};
    if (::fstat(fd_, &st) != 0) return errno;
    if (S_ISDIR(st.st_mode)) return EISDIR;
    size_ = static_cast<std::uint64_t>(st.st_size);
    return 0;
  }

  std::uint64_t size() const { return size_; }

  // n contiguous bytes at offset, valid until the next call; nullptr past the end.
  const std::uint8_t* bytes(std::uint64_t offset, std::size_t n) {
    if (offset > size_ || n > size_ - offset) return nullptr;
    if (offset >= buf_offset_ && offset + n <= buf_offset_ + buf_len_) {
      return buf_.data() + (offset - buf_offset_);
    }
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(std::max(kWindowBytes, n), size_ - offset));
    if (buf_.size() < want) buf_.resize(want);
    std::size_t got = 0;
    while (got < want) {
      const ssize_t r = ::pread(fd_, buf_.data() + got, want - got, static_cast<off_t>(offset + got));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      got += static_cast<std::size_t>(r);
    }
    buf_offset_ = offset;
    buf_len_ = got;
    if (got < n) return nullptr;  // read error or the file shrank: treat as its end
    return buf_.data();
  }

 private:
  static constexpr std::size_t kWindowBytes = 1u << 20;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::vector<std::uint8_t> buf_;
  std::uint64_t buf_offset_ = 0;
  std::size_t buf_len_ = 0;
};

enum class Check { kValid, kBadHeader, kTruncated, kBadCrc, kBadChunk };

const char* reason_text(Check c) {
  switch (c) {
    case Check::kBadHeader: return "no valid record header";
    case Check::kTruncated: return "record cut off by the end of the file";
    case Check::kBadCrc: return "record CRC mismatch";
    case Check::kBadChunk: return "chunk content damaged";  // the detail is appended
    case Check::kValid: break;
  }
  return "";
}

// A chunk holds SCHEMA, DATA, EVENT and ATTACHMENT records only (FORMAT.md); a SESSION,
// SYNC, INDEX or CHUNK inside one would upset the record counts, so it is skipped as unknown.
bool may_be_in_chunk(std::uint8_t type) {
  switch (static_cast<RecordType>(type)) {
    case RecordType::kSchema:
    case RecordType::kData:
    case RecordType::kEvent:
    case RecordType::kAttachment: return true;
    default: return false;
  }
}

struct DctxFree {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

}  // namespace

struct RunLogReader::State {
  std::string path;
  FileWindow file;
  FileHeader header;
  std::optional<IndexRecord> index;
  ReadStats stats;
  std::uint64_t pos = 0;
  std::uint64_t scan_end = 0;  // file size, minus the trailer of a clean log
  std::uint64_t first_record_offset = 0;

  // The damaged region being skipped, if any.
  bool region_open = false;
  DamagedRegion region;
  Check region_cause = Check::kValid;
  bool region_after_index = false;
  RecordType last_type = RecordType::kSession;
  bool have_last_type = false;

  // Exact loss counting from SYNC markers (see FORMAT.md "Recovery").
  bool session_known = false;
  std::uint32_t session_id = 0;
  std::uint64_t session_base_records = 0;       // stats.records before the SESSION record
  std::uint64_t session_lost_records = 0;       // already attributed to regions of this session
  std::vector<std::size_t> regions_since_sync;  // indices into stats.damaged
  std::uint64_t valid_bytes = 0;
  std::uint64_t bad_chunk_records = 0;  // record count of the damaged chunk opening a region
  std::uint64_t cut_chunk_records = 0;  // ... of the chunk cut by the end of the file

  // The CHUNK being read (format 1.2): its records decompressed, the next one at chunk_pos.
  bool in_chunk = false;
  std::vector<std::uint8_t> chunk_raw;
  std::size_t chunk_pos = 0;
  std::uint64_t chunk_offset = 0;
  std::uint64_t chunk_size = 0;
  std::unique_ptr<ZSTD_DCtx, DctxFree> zstd;

  // Checks the record at `at` against `end`; on kValid fills `header`.
  Check check_at(std::uint64_t at, std::uint64_t end, RecordHeader& h) {
    if (end - at < kRecordHeaderBytes) return Check::kTruncated;
    const std::uint8_t* p = file.bytes(at, kRecordHeaderBytes);
    if (p == nullptr) return Check::kTruncated;
    if (!detail::parse_record_header(p, h)) return Check::kBadHeader;
    const std::uint64_t size = kRecordOverheadBytes + h.payload_bytes;
    if (size > end - at) return Check::kTruncated;
    p = file.bytes(at, static_cast<std::size_t>(size));
    if (p == nullptr) return Check::kTruncated;
    const std::size_t covered = static_cast<std::size_t>(size) - kRecordCrcBytes;
    if (detail::load_u32(p + covered) != detail::crc32_of(p, covered)) return Check::kBadCrc;
    return Check::kValid;
  }

  // Next offset >= from holding a record header whose header CRC checks (scan_end if none).
  std::uint64_t find_next_header(std::uint64_t from) {
    constexpr std::size_t kChunk = 64 * 1024;
    std::uint64_t at = from;
    while (at < scan_end && scan_end - at >= kRecordHeaderBytes) {
      const std::size_t avail = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, scan_end - at));
      const std::uint8_t* p = file.bytes(at, avail);
      if (p == nullptr) return scan_end;
      const std::size_t starts = avail - kRecordHeaderBytes + 1;  // full header in chunk
      const auto* hit = static_cast<const std::uint8_t*>(std::memchr(p, kRecordMagic[0], starts));
      if (hit == nullptr) {
        at += starts;
        continue;
      }
      RecordHeader h;
      if (detail::parse_record_header(hit, h)) return at + static_cast<std::uint64_t>(hit - p);
      at += static_cast<std::uint64_t>(hit - p) + 1;
    }
    return scan_end;
  }

  void open_region(std::uint64_t at, Check cause) {
    if (region_open) return;
    region_open = true;
    region = DamagedRegion{};
    region.offset = at;
    region_cause = cause;
    region_after_index = have_last_type && last_type == RecordType::kIndex;
    region.reason = region_after_index ? "incomplete trailer after the INDEX (close was interrupted)" : reason_text(cause);
  }

  std::uint64_t estimate_records(std::uint64_t length_bytes) const {
    if (region_after_index) return 0;
    if (region_cause == Check::kTruncated) return std::max<std::uint64_t>(1, cut_chunk_records);
    if (region_cause == Check::kBadChunk) return std::max<std::uint64_t>(1, bad_chunk_records);  // its CRC'd header says
    const std::uint64_t mean = stats.records > 0 ? std::max<std::uint64_t>(valid_bytes / stats.records, 16) : 64;
    return std::max<std::uint64_t>(1, (length_bytes + mean / 2) / mean);
  }

  void close_region(std::uint64_t end) {
    if (!region_open) return;
    region_open = false;
    region.length_bytes = end - region.offset;
    region.approx_records_lost = estimate_records(region.length_bytes);
    stats.bytes_skipped += region.length_bytes;
    stats.approx_records_lost += region.approx_records_lost;
    ++stats.damaged_region_count;
    stats.truncated_tail = (end == scan_end);
    if (stats.damaged.size() < kMaxStoredRegions) {
      regions_since_sync.push_back(stats.damaged.size());
      stats.damaged.push_back(region);
    }
  }

  // A SYNC marker says how many records its session wrote before it: the shortfall since
  // the previous marker is exact when one damaged region lies between them.
  void reconcile(const SyncRecord& sync, std::uint64_t records_before) {
    if (!session_known || sync.session_id != session_id) {
      // The SESSION record was lost (or we seeked): adopt this session without a verdict.
      session_known = true;
      session_id = sync.session_id;
      session_base_records = records_before >= sync.session_record_count ? records_before - sync.session_record_count : 0;
      session_lost_records = 0;
      regions_since_sync.clear();
      return;
    }
    const std::uint64_t expected = session_base_records + sync.session_record_count;
    const std::uint64_t lost_total = expected > records_before ? expected - records_before : 0;
    const std::uint64_t lost_new = lost_total > session_lost_records ? lost_total - session_lost_records : 0;
    if (regions_since_sync.size() == 1) {
      DamagedRegion& r = stats.damaged[regions_since_sync.front()];
      stats.approx_records_lost = stats.approx_records_lost - r.approx_records_lost + lost_new;
      r.approx_records_lost = lost_new;
      r.records_lost_exact = true;
    }
    session_lost_records = std::max(session_lost_records, lost_total);
    regions_since_sync.clear();
  }

  void account(const Record& record) {
    const std::uint64_t records_before = stats.records;
    ++stats.records;
    if (!record.in_chunk) valid_bytes += record.size_bytes;  // a chunk's bytes count once, when opened
    last_type = record.type;
    have_last_type = true;
    switch (record.type) {
      case RecordType::kSchema: ++stats.schema_records; break;
      case RecordType::kData: ++stats.data_records; break;
      case RecordType::kEvent: ++stats.event_records; break;
      case RecordType::kIndex: ++stats.index_records; break;
      case RecordType::kAttachment: ++stats.attachment_records; break;
      case RecordType::kChunk: break;  // never returned
      case RecordType::kSync:
        ++stats.sync_records;
        reconcile(std::get<SyncRecord>(record.body), records_before);
        break;
      case RecordType::kSession: {
        ++stats.session_records;
        session_known = true;
        session_id = std::get<SessionRecord>(record.body).session_id;
        session_base_records = records_before;
        session_lost_records = 0;
        regions_since_sync.clear();
        break;
      }
    }
  }

  // Decompresses and checks a CHUNK (payload CRC already verified); "" or what is wrong.
  std::string open_chunk(std::span<const std::uint8_t> payload, std::uint64_t offset, std::uint64_t size) {
    detail::ChunkHeader ch;
    bad_chunk_records = 0;
    if (!detail::parse_chunk_header(payload, ch)) return "shorter than a chunk header";
    bad_chunk_records = ch.record_count;
    if (ch.raw_bytes > kMaxPayloadBytes) return "raw size " + std::to_string(ch.raw_bytes) + " over the 64 MiB bound";
    const std::span<const std::uint8_t> data = payload.subspan(detail::kChunkPayloadHeaderBytes);
    chunk_raw.resize(ch.raw_bytes);
    if (ch.codec == kChunkStored) {
      if (data.size() != ch.raw_bytes) return "stored size differs from its raw size";
      std::copy(data.begin(), data.end(), chunk_raw.begin());
    } else if (ch.codec == kChunkZstd) {
      if (!zstd) zstd.reset(ZSTD_createDCtx());
      const std::size_t n = ZSTD_decompressDCtx(zstd.get(), chunk_raw.data(), chunk_raw.size(), data.data(), data.size());
      if (ZSTD_isError(n)) return std::string("zstd: ") + ZSTD_getErrorName(n);
      if (n != ch.raw_bytes) return "decompresses to " + std::to_string(n) + " bytes, not " + std::to_string(ch.raw_bytes);
    } else {
      return "unknown codec " + std::to_string(ch.codec);
    }
    if (detail::crc32_of(chunk_raw.data(), chunk_raw.size()) != ch.raw_crc) return "CRC of the decompressed records mismatch";
    std::size_t at = 0;
    std::uint64_t count = 0;
    while (chunk_raw.size() - at >= kInnerRecordHeaderBytes) {
      const std::uint32_t n = detail::load_u32(&chunk_raw[at + 1]);
      if (n > chunk_raw.size() - at - kInnerRecordHeaderBytes) break;
      at += kInnerRecordHeaderBytes + n;
      ++count;
    }
    if (at != chunk_raw.size() || count != ch.record_count) return "records do not frame as its header says";
    ++stats.chunks;
    stats.chunk_bytes += size;
    stats.chunk_raw_bytes += ch.raw_bytes;
    in_chunk = true;
    chunk_pos = 0;
    chunk_offset = offset;
    chunk_size = size;
    valid_bytes += size;
    return "";
  }

  // A CHUNK cut by the end of the file: its (unverified) record count is the best estimate
  // of what the cut lost; a plain record cut short is one record.
  void note_cut_chunk(std::uint64_t at, Check c, const RecordHeader& h) {
    cut_chunk_records = 0;
    if (c != Check::kTruncated || h.type != static_cast<std::uint8_t>(RecordType::kChunk)) return;
    const std::uint8_t* p = file.bytes(at, kRecordHeaderBytes + detail::kChunkPayloadHeaderBytes);
    detail::ChunkHeader ch;
    if (p != nullptr && detail::parse_chunk_header({p + kRecordHeaderBytes, detail::kChunkPayloadHeaderBytes}, ch)) {
      cut_chunk_records = std::min<std::uint64_t>(ch.record_count, h.payload_bytes);
    }
  }

  // Next record of the open chunk; false (and the chunk closed) after its last.
  bool next_in_chunk(Record& record) {
    while (chunk_pos < chunk_raw.size()) {
      const std::uint8_t type = chunk_raw[chunk_pos];
      const std::uint32_t n = detail::load_u32(&chunk_raw[chunk_pos + 1]);
      const std::span<const std::uint8_t> payload(chunk_raw.data() + chunk_pos + kInnerRecordHeaderBytes, n);
      chunk_pos += kInnerRecordHeaderBytes + n;
      if (!may_be_in_chunk(type) || !detail::decode_payload(type, payload, record.body)) {
        ++stats.unknown_records;  // intact, but of a type this reader does not know (or one a chunk never holds)
        continue;
      }
      record.type = static_cast<RecordType>(type);
      record.offset = chunk_offset;
      record.size_bytes = chunk_size;
      record.in_chunk = true;
      account(record);
      return true;
    }
    in_chunk = false;
    return false;
  }

  // A clean log ends with INDEX + trailer; then the scan stops before the trailer.
  void read_index() {
    const std::uint64_t size = file.size();
    if (size < first_record_offset + kRecordOverheadBytes + kTrailerBytes) return;
    const std::uint8_t* t = file.bytes(size - kTrailerBytes, kTrailerBytes);
    std::uint64_t index_offset = 0;
    std::uint32_t index_bytes = 0;
    if (t == nullptr || !detail::parse_trailer(t, index_offset, index_bytes)) return;
    if (index_offset < first_record_offset || index_offset > size - kTrailerBytes ||
        index_bytes != size - kTrailerBytes - index_offset) {
      return;
    }
    RecordHeader h;
    if (check_at(index_offset, size - kTrailerBytes, h) != Check::kValid) return;
    if (h.type != static_cast<std::uint8_t>(RecordType::kIndex)) return;
    if (kRecordOverheadBytes + h.payload_bytes != index_bytes) return;
    const std::uint8_t* p = file.bytes(index_offset, index_bytes);
    RecordBody body;
    if (p == nullptr || !detail::decode_payload(h.type, {p + kRecordHeaderBytes, h.payload_bytes}, body)) return;
    index = std::get<IndexRecord>(std::move(body));
    stats.index_present = true;
    scan_end = size - kTrailerBytes;
  }
};

RunLogReader::RunLogReader() : s_(std::make_unique<State>()) {}
RunLogReader::~RunLogReader() = default;

void RunLogReader::open(const std::string& path) {
  s_ = std::make_unique<State>();
  State& s = *s_;
  s.path = path;
  if (const int err = s.file.open(path); err != 0) {
    throw LogError("cannot open run log '" + path + "': " + std::strerror(err));
  }
  const std::uint64_t size = s.file.size();
  if (size < kFileMagic.size()) {
    throw LogError("'" + path + "' is not a run log: " +
                   (size == 0 ? std::string("the file is empty") : "only " + std::to_string(size) + " bytes"));
  }
  const auto head_bytes = static_cast<std::size_t>(std::min<std::uint64_t>(size, detail::kMaxFileHeaderBytes));
  const std::uint8_t* head = s.file.bytes(0, head_bytes);
  if (head == nullptr) throw LogError("cannot read run log '" + path + "'");
  switch (detail::parse_file_header({head, head_bytes}, s.header)) {
    case detail::HeaderStatus::kTooShort:
    case detail::HeaderStatus::kBadMagic: throw LogError("'" + path + "' is not a run log (bad magic bytes)");
    case detail::HeaderStatus::kBadVersion:
      throw LogError("run log '" + path + "' has format version " + std::to_string(s.header.version_major) + "." +
                     std::to_string(s.header.version_minor) + "; this reader reads version " + std::to_string(kVersionMajor) +
                     ".x");
    case detail::HeaderStatus::kDamaged:
      // Records after a damaged header are still worth reading: scan for them.
      s.stats.header_damaged = true;
      s.first_record_offset = kFileMagic.size();
      break;
    case detail::HeaderStatus::kOk: s.first_record_offset = s.header.header_bytes; break;
  }
  s.scan_end = size;
  s.pos = s.first_record_offset;
  s.read_index();
}

bool RunLogReader::next(Record& record) {
  State& s = *s_;
  while (s.in_chunk || s.pos < s.scan_end) {
    if (s.in_chunk) {
      if (s.next_in_chunk(record)) return true;
      continue;
    }
    RecordHeader h;
    const Check c = s.check_at(s.pos, s.scan_end, h);
    if (c != Check::kValid) {
      if (!s.region_open) s.note_cut_chunk(s.pos, c, h);
      s.open_region(s.pos, c);
      s.pos = s.find_next_header(s.pos + 1);
      continue;
    }
    s.close_region(s.pos);
    const std::uint64_t offset = s.pos;
    const std::uint64_t size = kRecordOverheadBytes + h.payload_bytes;
    s.pos += size;
    // check_at just loaded the whole record: this does not reload the window.
    const std::uint8_t* p = s.file.bytes(offset, static_cast<std::size_t>(size));
    if (h.type == static_cast<std::uint8_t>(RecordType::kChunk)) {
      if (const std::string why = s.open_chunk({p + kRecordHeaderBytes, h.payload_bytes}, offset, size); !why.empty()) {
        s.open_region(offset, Check::kBadChunk);  // intact framing, unusable content: the chunk is lost
        s.region.reason += ": " + why;
      }
      continue;
    }
    if (!detail::decode_payload(h.type, {p + kRecordHeaderBytes, h.payload_bytes}, record.body)) {
      ++s.stats.unknown_records;  // intact framing, unknown type: a newer writer's record
      continue;
    }
    record.type = static_cast<RecordType>(h.type);
    record.offset = offset;
    record.size_bytes = size;
    record.in_chunk = false;
    s.account(record);
    return true;
  }
  s.close_region(s.scan_end);
  s.pos = s.scan_end;
  return false;
}

void RunLogReader::seek(std::uint64_t offset) {
  State& s = *s_;
  s.region_open = false;
  s.in_chunk = false;
  s.session_known = false;
  s.regions_since_sync.clear();
  s.pos = std::clamp(offset, s.first_record_offset, s.scan_end);
}

const std::string& RunLogReader::path() const { return s_->path; }
const FileHeader& RunLogReader::header() const { return s_->header; }
std::uint64_t RunLogReader::file_size_bytes() const { return s_->file.size(); }
const std::optional<IndexRecord>& RunLogReader::index() const { return s_->index; }
const ReadStats& RunLogReader::stats() const { return s_->stats; }

}  // namespace hil::logs
