// Transmit side: one transfer (header + serialized payload) -> the CAN frames that carry it.
// Rules (v0 spec, "CAN bus transport layer"; libcanard v0 canardBroadcast/canardRequestOrRespond):
//  - payload <= 7 bytes: a single frame, payload then tail byte 0xC0 | transfer_id;
//  - otherwise the byte stream [CRC low, CRC high, payload...] is cut into 7-byte chunks, each
//    followed by a tail byte: SOT on the first, EOT on the last, toggle 0,1,0,... from the first;
//    the CRC is transfer_crc(signature, payload) (crc.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/can/dsdl_types.hpp"
#include "hil/can/frame.hpp"

namespace hil::can {

// Frames needed for `payload_bytes` bytes.
constexpr std::size_t frames_for_payload(std::size_t payload_bytes) {
  return payload_bytes <= kFrameMaxDataBytes - 1 ? 1 : (payload_bytes + 2 + 6) / 7;
}
// 54 for the 376-byte GetNodeInfo response.
inline constexpr std::size_t kMaxFramesPerTransfer = frames_for_payload(kMaxPayloadBytes);

struct TransferHeader {
  TransferKind kind = TransferKind::kMessage;
  std::uint16_t data_type_id = 0;           // message type id, or service type id (<= 255)
  std::uint64_t data_type_signature = 0;    // seeds the multi-frame CRC
  std::uint8_t priority = kPriorityMedium;  // 0..31
  std::uint8_t source_node_id = 0;          // 1..127
  std::uint8_t destination_node_id = 0;     // services: 1..127; ignored for messages
  std::uint8_t transfer_id = 0;             // taken modulo 32
};

struct TxFrames {
  std::array<Frame, kMaxFramesPerTransfer> frames{};
  std::size_t count = 0;
  std::span<const Frame> view() const { return {frames.data(), count}; }
};

enum class TxResult : std::uint8_t {
  kOk,
  kBadPriority,      // > 31
  kBadNodeId,        // source 0 (anonymous: not supported) or > 127; service destination 0 or > 127
  kBadDataTypeId,    // service type id > 255
  kPayloadTooLarge,  // > kMaxPayloadBytes
};

// Fills `out` (count 0 on error).
TxResult build_frames(const TransferHeader& header, std::span<const std::uint8_t> payload, TxFrames& out);

// Header for type T (a struct of dsdl_types.hpp). `destination_node_id` only for services.
template <typename T>
constexpr TransferHeader make_header(std::uint8_t priority, std::uint8_t source_node_id, std::uint8_t transfer_id,
                                     std::uint8_t destination_node_id = 0) {
  TransferHeader h;
  h.kind = T::kKind;
  h.data_type_id = T::kDataTypeId;
  h.data_type_signature = T::kSignature;
  h.priority = priority;
  h.source_node_id = source_node_id;
  h.destination_node_id = destination_node_id;
  h.transfer_id = transfer_id;
  return h;
}

// encode() then build_frames(), for type T with header make_header<T>(...).
template <typename T>
TxResult encode_frames(const T& value, const TransferHeader& header, TxFrames& out) {
  const auto payload = encode(value);
  return build_frames(header, payload.view(), out);
}

}  // namespace hil::can
