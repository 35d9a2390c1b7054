// The run log stores each sample exactly as DDS carries it: a SerializedPayload_t's bytes
// (4-byte encapsulation header + CDR). These helpers convert with a generated PubSubType.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace hil::logs {

// Serialized bytes of `sample`; empty if the type refuses it (e.g. an oversized sequence).
template <typename PubSubType, typename Sample>
std::vector<std::uint8_t> serialize_sample(PubSubType& type, Sample& sample) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) return {};
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

// The same bytes, serialized into `buf` (kept by the caller: no allocation per sample once it
// is large enough); valid until the next call. The buffer is zeroed first, as a new payload
// is: CDR's alignment padding is skipped, not written.
template <typename PubSubType, typename Sample>
std::span<const std::uint8_t> serialize_sample_into(PubSubType& type, Sample& sample,
                                                    eprosima::fastrtps::rtps::SerializedPayload_t& buf) {
  const std::uint32_t size = type.getSerializedSizeProvider(&sample)();
  buf.reserve(size);
  if (size > 0) std::memset(buf.data, 0, size);
  buf.length = 0;
  buf.pos = 0;
  if (!type.serialize(&sample, &buf)) return {};
  return {buf.data, buf.length};
}

// False on malformed bytes (never throws: damaged-but-CRC-valid data must not end an export).
template <typename PubSubType, typename Sample>
bool deserialize_sample(PubSubType& type, std::span<const std::uint8_t> bytes, Sample& sample) {
  thread_local eprosima::fastrtps::rtps::SerializedPayload_t payload;  // reused: no malloc per sample
  payload.reserve(static_cast<std::uint32_t>(bytes.size()));
  if (!bytes.empty()) std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &sample);
  } catch (...) {
    return false;
  }
}

}  // namespace hil::logs
