#include "record_codec.hpp"

#include <zlib.h>

#include <algorithm>

namespace hil::logs {

const char* to_string(RecordType type) {
  switch (type) {
    case RecordType::kSchema: return "SCHEMA";
    case RecordType::kData: return "DATA";
    case RecordType::kEvent: return "EVENT";
    case RecordType::kSync: return "SYNC";
    case RecordType::kSession: return "SESSION";
    case RecordType::kIndex: return "INDEX";
    case RecordType::kAttachment: return "ATTACHMENT";
    case RecordType::kChunk: return "CHUNK";
  }
  return "UNKNOWN";
}

const char* to_string(Severity severity) {
  switch (severity) {
    case Severity::kDebug: return "DEBUG";
    case Severity::kInfo: return "INFO";
    case Severity::kWarning: return "WARNING";
    case Severity::kError: return "ERROR";
    case Severity::kCritical: return "CRITICAL";
  }
  return "UNKNOWN";
}

const char* to_string(SessionStart start) {
  switch (start) {
    case SessionStart::kNew: return "new file";
    case SessionStart::kAppendAfterCleanClose: return "append after clean close";
    case SessionStart::kAppendAfterUncleanEnd: return "append after unclean end (recorder died)";
  }
  return "unknown";
}

}  // namespace hil::logs

namespace hil::logs::detail {

std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size) {
  // zlib's length is uInt; records are bounded by kMaxPayloadBytes, far below 4 GiB.
  return static_cast<std::uint32_t>(::crc32(0L, data, static_cast<uInt>(size)));
}

std::size_t begin_record(Bytes& out) {
  const std::size_t start = out.size();
  out.resize(start + kRecordHeaderBytes);
  return start;
}

void end_record(Bytes& out, std::size_t start, RecordType type) {
  const auto payload_bytes = static_cast<std::uint32_t>(out.size() - start - kRecordHeaderBytes);
  std::uint8_t* h = out.data() + start;
  h[0] = kRecordMagic[0];
  h[1] = kRecordMagic[1];
  h[2] = static_cast<std::uint8_t>(type);
  h[3] = 0;  // flags, reserved
  store_u32(h + 4, payload_bytes);
  store_u32(h + 8, crc32_of(h, 8));
  // Computed before put_u32 may reallocate `out`.
  const std::uint32_t crc = crc32_of(out.data() + start, out.size() - start);
  put_u32(out, crc);
}

void put_chunk_header(Bytes& out, const ChunkHeader& chunk) {
  put_u8(out, chunk.codec);
  put_u32(out, chunk.record_count);
  put_u32(out, chunk.raw_bytes);
  put_u32(out, chunk.raw_crc);
}

bool parse_chunk_header(std::span<const std::uint8_t> payload, ChunkHeader& chunk) {
  if (payload.size() < kChunkPayloadHeaderBytes) return false;
  chunk.codec = payload[0];
  chunk.record_count = load_u32(&payload[1]);
  chunk.raw_bytes = load_u32(&payload[5]);
  chunk.raw_crc = load_u32(&payload[9]);
  return true;
}

std::size_t begin_inner_record(Bytes& out, RecordType type) {
  const std::size_t start = out.size();
  out.push_back(static_cast<std::uint8_t>(type));
  out.resize(start + kInnerRecordHeaderBytes);
  return start;
}

void end_inner_record(Bytes& out, std::size_t start) {
  store_u32(out.data() + start + 1, static_cast<std::uint32_t>(out.size() - start - kInnerRecordHeaderBytes));
}

void put_schema_payload(Bytes& out, const SchemaRecord& schema) {
  put_u16(out, schema.topic_id);
  put_str16(out, schema.topic_name);
  put_str16(out, schema.type_name);
  put_str32(out, schema.definition);
}

void put_data_payload(Bytes& out, std::uint16_t topic_id, std::int64_t recv_time_ns, std::int64_t source_time_ns,
                      std::uint32_t seq, std::span<const std::uint8_t> sample) {
  put_u16(out, topic_id);
  put_i64(out, recv_time_ns);
  put_i64(out, source_time_ns);
  put_u32(out, seq);
  put_bytes(out, sample);
}

void put_event_payload(Bytes& out, const EventRecord& event) {
  put_i64(out, event.recv_time_ns);
  put_i64(out, event.source_time_ns);
  put_u8(out, static_cast<std::uint8_t>(event.severity));
  put_str16(out, event.source_node);
  put_str32(out, event.text);
}

void put_sync_payload(Bytes& out, const SyncRecord& sync) {
  put_bytes(out, kSyncPattern);
  put_u32(out, sync.session_id);
  put_u64(out, sync.session_record_count);
  put_i64(out, sync.max_source_time_ns);
  put_i64(out, sync.wall_time_ns);
}

void put_session_payload(Bytes& out, const SessionRecord& session) {
  put_u32(out, session.session_id);
  put_u8(out, static_cast<std::uint8_t>(session.start));
  put_i64(out, session.wall_time_ns);
  put_i64(out, session.monotonic_time_ns);
  put_u64(out, session.truncated_bytes);
  put_u64(out, session.previous_record_count);
  put_u32(out, session.writer_pid);
  put_str16(out, session.label);
}

void put_index_payload(Bytes& out, const IndexRecord& index) {
  put_u32(out, static_cast<std::uint32_t>(index.topics.size()));
  for (const TopicIndexEntry& t : index.topics) {
    put_u16(out, t.topic_id);
    put_u64(out, t.count);
    put_i64(out, t.first_source_time_ns);
    put_i64(out, t.last_source_time_ns);
    put_i64(out, t.first_recv_time_ns);
    put_i64(out, t.last_recv_time_ns);
  }
  put_u64(out, index.event_count);
  put_u32(out, index.session_count);
  put_u32(out, static_cast<std::uint32_t>(index.syncs.size()));
  for (const SyncIndexEntry& s : index.syncs) {
    put_u64(out, s.offset);
    put_i64(out, s.max_source_time_ns);
  }
}

void put_attachment_payload(Bytes& out, const AttachmentRecord& attachment) {
  put_str16(out, attachment.name);
  put_str32(out, attachment.content);
}

bool parse_record_header(const std::uint8_t* p, RecordHeader& header) {
  if (p[0] != kRecordMagic[0] || p[1] != kRecordMagic[1]) return false;
  if (load_u32(p + 8) != crc32_of(p, 8)) return false;
  header.type = p[2];
  header.flags = p[3];
  header.payload_bytes = load_u32(p + 4);
  return header.payload_bytes <= kMaxPayloadBytes;
}

namespace {

// Fixed-size arrays in an INDEX payload: refuse counts the payload cannot hold before
// reserving memory for them.
constexpr std::size_t kTopicIndexEntryBytes = 2 + 8 + 4 * 8;
constexpr std::size_t kSyncIndexEntryBytes = 8 + 8;

bool decode_schema(ByteReader& in, SchemaRecord& s) {
  s.topic_id = in.u16();
  s.topic_name = in.str16();
  s.type_name = in.str16();
  s.definition = in.str32();
  return in.ok();
}

bool decode_data(ByteReader& in, DataRecord& d) {
  d.topic_id = in.u16();
  d.recv_time_ns = in.i64();
  d.source_time_ns = in.i64();
  d.seq = in.u32();
  d.payload = in.rest();
  return in.ok();
}

bool decode_event(ByteReader& in, EventRecord& e) {
  e.recv_time_ns = in.i64();
  e.source_time_ns = in.i64();
  e.severity = static_cast<Severity>(in.u8());
  e.source_node = in.str16();
  e.text = in.str32();
  return in.ok();
}

bool decode_sync(ByteReader& in, SyncRecord& s) {
  auto pattern = in.bytes(kSyncPattern.size());
  if (!in.ok() || !std::equal(pattern.begin(), pattern.end(), kSyncPattern.begin())) return false;
  s.session_id = in.u32();
  s.session_record_count = in.u64();
  s.max_source_time_ns = in.i64();
  s.wall_time_ns = in.i64();
  return in.ok();
}

bool decode_session(ByteReader& in, SessionRecord& s) {
  s.session_id = in.u32();
  s.start = static_cast<SessionStart>(in.u8());
  s.wall_time_ns = in.i64();
  s.monotonic_time_ns = in.i64();
  s.truncated_bytes = in.u64();
  s.previous_record_count = in.u64();
  s.writer_pid = in.u32();
  s.label = in.str16();
  return in.ok();
}

bool decode_index(ByteReader& in, IndexRecord& index) {
  const std::uint32_t topic_count = in.u32();
  if (!in.ok() || topic_count > in.remaining() / kTopicIndexEntryBytes) return false;
  index.topics.resize(topic_count);
  for (TopicIndexEntry& t : index.topics) {
    t.topic_id = in.u16();
    t.count = in.u64();
    t.first_source_time_ns = in.i64();
    t.last_source_time_ns = in.i64();
    t.first_recv_time_ns = in.i64();
    t.last_recv_time_ns = in.i64();
  }
  index.event_count = in.u64();
  index.session_count = in.u32();
  const std::uint32_t sync_count = in.u32();
  if (!in.ok() || sync_count > in.remaining() / kSyncIndexEntryBytes) return false;
  index.syncs.resize(sync_count);
  for (SyncIndexEntry& s : index.syncs) {
    s.offset = in.u64();
    s.max_source_time_ns = in.i64();
  }
  return in.ok();
}

bool decode_attachment(ByteReader& in, AttachmentRecord& a) {
  a.name = in.str16();
  a.content = in.str32();
  return in.ok();
}

// Decodes one record type into a fresh body. Bytes after the known fields are ignored
// (a later minor version may append fields), except in DATA where they are the sample.
template <typename T, typename Decode>
bool decode_into(std::span<const std::uint8_t> payload, RecordBody& body, Decode decode) {
  ByteReader in(payload);
  T value;
  if (!decode(in, value)) return false;
  body = std::move(value);
  return true;
}

}  // namespace

bool decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload, RecordBody& body) {
  switch (static_cast<RecordType>(type)) {
    case RecordType::kSchema: return decode_into<SchemaRecord>(payload, body, decode_schema);
    case RecordType::kData: return decode_into<DataRecord>(payload, body, decode_data);
    case RecordType::kEvent: return decode_into<EventRecord>(payload, body, decode_event);
    case RecordType::kSync: return decode_into<SyncRecord>(payload, body, decode_sync);
    case RecordType::kSession: return decode_into<SessionRecord>(payload, body, decode_session);
    case RecordType::kIndex: return decode_into<IndexRecord>(payload, body, decode_index);
    case RecordType::kAttachment: return decode_into<AttachmentRecord>(payload, body, decode_attachment);
    case RecordType::kChunk: break;  // a container: the reader opens it, it has no body
  }
  return false;
}

Bytes encode_file_header(std::int64_t created_wall_time_ns, std::string_view label) {
  Bytes out;
  put_bytes(out, kFileMagic);
  put_u16(out, kVersionMajor);
  put_u16(out, kVersionMinor);
  put_u32(out, static_cast<std::uint32_t>(kFileHeaderFixedBytes + label.size()));
  put_i64(out, created_wall_time_ns);
  put_str16(out, label);
  put_u32(out, crc32_of(out.data(), out.size()));
  return out;
}

HeaderStatus parse_file_header(std::span<const std::uint8_t> bytes, FileHeader& header) {
  if (bytes.size() < kFileMagic.size()) return HeaderStatus::kTooShort;
  if (!std::equal(kFileMagic.begin(), kFileMagic.end(), bytes.begin())) return HeaderStatus::kBadMagic;
  if (bytes.size() < 16) return HeaderStatus::kDamaged;
  header.version_major = load_u16(&bytes[8]);
  header.version_minor = load_u16(&bytes[10]);
  if (header.version_major != kVersionMajor) return HeaderStatus::kBadVersion;
  const std::uint32_t header_bytes = load_u32(&bytes[12]);
  if (header_bytes < kFileHeaderFixedBytes || header_bytes > bytes.size()) return HeaderStatus::kDamaged;
  if (load_u32(&bytes[header_bytes - 4]) != crc32_of(bytes.data(), header_bytes - 4)) {
    return HeaderStatus::kDamaged;
  }
  ByteReader in(bytes.subspan(16, header_bytes - 4 - 16));
  header.header_bytes = header_bytes;
  header.created_wall_time_ns = in.i64();
  header.label = in.str16();
  return in.ok() ? HeaderStatus::kOk : HeaderStatus::kDamaged;
}

Bytes encode_trailer(std::uint64_t index_offset, std::uint32_t index_record_bytes) {
  Bytes out;
  put_u64(out, index_offset);
  put_u32(out, index_record_bytes);
  put_u32(out, crc32_of(out.data(), out.size()));
  put_bytes(out, kTrailerMagic);
  return out;
}

bool parse_trailer(const std::uint8_t* p, std::uint64_t& index_offset, std::uint32_t& index_record_bytes) {
  if (!std::equal(kTrailerMagic.begin(), kTrailerMagic.end(), p + 16)) return false;
  if (load_u32(p + 12) != crc32_of(p, 12)) return false;
  index_offset = load_u64(p);
  index_record_bytes = load_u32(p + 8);
  return true;
}

}  // namespace hil::logs::detail
