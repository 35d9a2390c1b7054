// Encoding and decoding of the run log's file header, records and trailer (FORMAT.md).
// Internal to hil_logs: shared by the writer and the reader.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "byte_io.hpp"
#include "hil/logs/format.hpp"

namespace hil::logs::detail {

std::uint32_t crc32_of(const std::uint8_t* data, std::size_t size);

// Fixed part of a DATA payload before the sample bytes: topic, recv, source, seq.
inline constexpr std::size_t kDataPayloadHeaderBytes = 2 + 8 + 8 + 4;
inline constexpr std::size_t kSyncPayloadBytes = 16 + 4 + 8 + 8 + 8;
inline constexpr std::size_t kFileHeaderFixedBytes = 8 + 2 + 2 + 4 + 8 + 2 + 4;  // with empty label
inline constexpr std::size_t kMaxFileHeaderBytes = 1u << 20;

// A record is built in place at the end of `out`: begin_record() reserves the header, the
// caller appends the payload, end_record() fills the header and appends the CRC.
// The payload must not exceed kMaxPayloadBytes.
std::size_t begin_record(Bytes& out);
void end_record(Bytes& out, std::size_t start, RecordType type);

void put_schema_payload(Bytes& out, const SchemaRecord& schema);
void put_data_payload(Bytes& out, std::uint16_t topic_id, std::int64_t recv_time_ns, std::int64_t source_time_ns,
                      std::uint32_t seq, std::span<const std::uint8_t> sample);
void put_event_payload(Bytes& out, const EventRecord& event);
void put_sync_payload(Bytes& out, const SyncRecord& sync);
void put_session_payload(Bytes& out, const SessionRecord& session);
void put_index_payload(Bytes& out, const IndexRecord& index);
void put_attachment_payload(Bytes& out, const AttachmentRecord& attachment);

// CHUNK payload: u8 codec, u32 record count, u32 raw bytes, u32 CRC-32 of the raw bytes,
// then the codec's bytes to the end of the payload.
inline constexpr std::size_t kChunkPayloadHeaderBytes = 1 + 4 + 4 + 4;
struct ChunkHeader {
  std::uint8_t codec = kChunkStored;
  std::uint32_t record_count = 0;
  std::uint32_t raw_bytes = 0;
  std::uint32_t raw_crc = 0;
};
void put_chunk_header(Bytes& out, const ChunkHeader& chunk);
// False if the payload is shorter than the chunk header.
bool parse_chunk_header(std::span<const std::uint8_t> payload, ChunkHeader& chunk);

// An inner record of a chunk: begin, append the payload, end (fills the length).
std::size_t begin_inner_record(Bytes& out, RecordType type);
void end_inner_record(Bytes& out, std::size_t start);

struct RecordHeader {
  std::uint8_t type = 0;  // raw: unknown types are framed but not decoded
  std::uint8_t flags = 0;
  std::uint32_t payload_bytes = 0;
};

// Checks magic, header CRC and the length bound of the kRecordHeaderBytes at `p`.
bool parse_record_header(const std::uint8_t* p, RecordHeader& header);

// Decodes a CRC-checked payload; false if the type is unknown or the payload malformed.
bool decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload, RecordBody& body);

Bytes encode_file_header(std::int64_t created_wall_time_ns, std::string_view label);

enum class HeaderStatus { kOk, kTooShort, kBadMagic, kBadVersion, kDamaged };
// `bytes` is the start of the file (up to kMaxFileHeaderBytes). kTooShort/kBadMagic/kBadVersion:
// not a readable run log; kDamaged: magic and version fine, the rest unusable.
HeaderStatus parse_file_header(std::span<const std::uint8_t> bytes, FileHeader& header);

Bytes encode_trailer(std::uint64_t index_offset, std::uint32_t index_record_bytes);
// `p` points at kTrailerBytes.
bool parse_trailer(const std::uint8_t* p, std::uint64_t& index_offset, std::uint32_t& index_record_bytes);

}  // namespace hil::logs::detail
