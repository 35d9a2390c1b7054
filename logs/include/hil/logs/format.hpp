// The run log file format (logs/FORMAT.md is the normative description):
// constants, record types and the decoded record structs shared by the writer and the reader.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace hil::logs {

// "\x89HILLOG\n": the high byte and the newline catch 7-bit and text-mode mangling (as PNG).
inline constexpr std::array<std::uint8_t, 8> kFileMagic = {0x89, 'H', 'I', 'L', 'L', 'O', 'G', '\n'};
inline constexpr std::uint16_t kVersionMajor = 1;  // readers refuse another major version
inline constexpr std::uint16_t kVersionMinor = 2;  // readers accept any minor version (1.1: ATTACHMENT, 1.2: CHUNK)

// Record framing: header (12 bytes) | payload | CRC-32 (4 bytes).
inline constexpr std::array<std::uint8_t, 2> kRecordMagic = {0xD7, 0x4C};
inline constexpr std::size_t kRecordHeaderBytes = 12;
inline constexpr std::size_t kRecordCrcBytes = 4;
inline constexpr std::size_t kRecordOverheadBytes = kRecordHeaderBytes + kRecordCrcBytes;
// Larger lengths are damage: it bounds what a reader ever buffers.
inline constexpr std::uint32_t kMaxPayloadBytes = 64u << 20;

// First 16 payload bytes of every SYNC record.
inline constexpr std::array<std::uint8_t, 16> kSyncPattern = {'H',  'I',  'L',  'S',  'Y',  'N',  'C',  0x00,
                                                              0xFF, 0x5A, 0xA5, 0xC3, 0x3C, 0x96, 0x69, 0x7E};

// CHUNK (format 1.2): inner records are `u8 type, u32 payload length, payload` (no framing
// of their own: the chunk's CRCs cover them). Codecs of the chunk's bytes:
inline constexpr std::uint8_t kChunkStored = 0;  // uncompressed (what did not shrink)
inline constexpr std::uint8_t kChunkZstd = 1;    // one zstd frame
inline constexpr std::size_t kInnerRecordHeaderBytes = 5;

// Fixed trailer after the INDEX record of a cleanly closed log.
inline constexpr std::array<std::uint8_t, 8> kTrailerMagic = {0x89, 'H', 'I', 'L', 'E', 'N', 'D', '\n'};
inline constexpr std::size_t kTrailerBytes = 24;

inline constexpr std::uint16_t kInvalidTopicId = 0xFFFF;
// "No time": e.g. the latest source time before any data was written.
inline constexpr std::int64_t kNoTime = std::numeric_limits<std::int64_t>::min();

enum class RecordType : std::uint8_t {
  kSchema = 1,
  kData = 2,
  kEvent = 3,
  kSync = 4,
  kSession = 5,
  kIndex = 6,
  kAttachment = 7,  // format 1.1: a file the run needs for replay (config.yaml, airframe.yaml, ...)
  kChunk = 8,       // format 1.2: records compressed together; a container, never returned by a reader
};
const char* to_string(RecordType type);

enum class Severity : std::uint8_t { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kCritical = 4 };
const char* to_string(Severity severity);

// How a writer session began: a new file, or an append by a restarted recorder.
enum class SessionStart : std::uint8_t {
  kNew = 0,
  kAppendAfterCleanClose = 1,
  kAppendAfterUncleanEnd = 2,  // the previous writer died: its unflushed tail is lost
};
const char* to_string(SessionStart start);

struct FileHeader {
  std::uint16_t version_major = 0;
  std::uint16_t version_minor = 0;
  std::uint32_t header_bytes = 0;         // total size of the header on disk
  std::int64_t created_wall_time_ns = 0;  // Unix epoch
  std::string label;
};

struct SchemaRecord {
  std::uint16_t topic_id = kInvalidTopicId;
  std::string topic_name;
  std::string type_name;   // DDS type name, e.g. "hil::msg::VehicleState"
  std::string definition;  // e.g. the IDL text
};

struct DataRecord {
  std::uint16_t topic_id = kInvalidTopicId;
  std::int64_t recv_time_ns = 0;    // recorder clock
  std::int64_t source_time_ns = 0;  // simulation time of the sample
  std::uint32_t seq = 0;
  // The serialized sample (encapsulation + CDR). From a reader: valid until its next next().
  std::span<const std::uint8_t> payload;
};

struct EventRecord {
  std::int64_t recv_time_ns = 0;
  std::int64_t source_time_ns = 0;
  Severity severity = Severity::kInfo;
  std::string source_node;
  std::string text;
};

struct SyncRecord {
  std::uint32_t session_id = 0;
  std::uint64_t session_record_count = 0;     // records of this session before this marker
  std::int64_t max_source_time_ns = kNoTime;  // largest source time written so far in the file
  std::int64_t wall_time_ns = 0;
};

struct SessionRecord {
  std::uint32_t session_id = 0;  // 0 for the file's first writer, +1 per append
  SessionStart start = SessionStart::kNew;
  std::int64_t wall_time_ns = 0;
  std::int64_t monotonic_time_ns = 0;
  std::uint64_t truncated_bytes = 0;        // partial tail the appender cut off
  std::uint64_t previous_record_count = 0;  // intact records the appender found
  std::uint32_t writer_pid = 0;
  std::string label;
};

struct TopicIndexEntry {
  std::uint16_t topic_id = kInvalidTopicId;
  std::uint64_t count = 0;
  std::int64_t first_source_time_ns = kNoTime;
  std::int64_t last_source_time_ns = kNoTime;
  std::int64_t first_recv_time_ns = kNoTime;
  std::int64_t last_recv_time_ns = kNoTime;
};

struct SyncIndexEntry {
  std::uint64_t offset = 0;  // file offset of the SYNC record
  std::int64_t max_source_time_ns = kNoTime;
};

struct IndexRecord {
  std::vector<TopicIndexEntry> topics;
  std::uint64_t event_count = 0;
  std::uint32_t session_count = 0;
  std::vector<SyncIndexEntry> syncs;
};

// A named document carried in the log (format 1.1), e.g. "config.yaml" with its text.
struct AttachmentRecord {
  std::string name;
  std::string content;
};

using RecordBody = std::variant<SchemaRecord, DataRecord, EventRecord, SyncRecord, SessionRecord, IndexRecord, AttachmentRecord>;

struct Record {
  RecordType type = RecordType::kData;
  // File offset and size (header + payload + CRC) of the record, or for a record inside a
  // CHUNK those of its chunk: the unit a reader resumes after and a damaged file loses.
  std::uint64_t offset = 0;
  std::uint64_t size_bytes = 0;
  bool in_chunk = false;
  RecordBody body;
};

// Thrown by open() calls only; the message names the file.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hil::logs
