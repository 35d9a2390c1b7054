#include "hil/logs/run_log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

enum class Check { kValid, kBadHeader, kTruncated, kBadCrc };

const char* reason_text(Check c) {
  switch (c) {
    case Check::kBadHeader: return "no valid record header";
    case Check::kTruncated: return "record cut off by the end of the file";
    case Check::kBadCrc: return "record CRC mismatch";
    case Check::kValid: break;
  }
  return "";
}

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
    if (region_cause == Check::kTruncated) return 1;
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
    valid_bytes += record.size_bytes;
    last_type = record.type;
    have_last_type = true;
    switch (record.type) {
      case RecordType::kSchema: ++stats.schema_records; break;
      case RecordType::kData: ++stats.data_records; break;
      case RecordType::kEvent: ++stats.event_records; break;
      case RecordType::kIndex: ++stats.index_records; break;
      case RecordType::kAttachment: ++stats.attachment_records; break;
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
  while (s.pos < s.scan_end) {
    RecordHeader h;
    const Check c = s.check_at(s.pos, s.scan_end, h);
    if (c != Check::kValid) {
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
    if (!detail::decode_payload(h.type, {p + kRecordHeaderBytes, h.payload_bytes}, record.body)) {
      ++s.stats.unknown_records;  // intact framing, unknown type: a newer writer's record
      continue;
    }
    record.type = static_cast<RecordType>(h.type);
    record.offset = offset;
    record.size_bytes = size;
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
