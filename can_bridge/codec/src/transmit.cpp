#include "hil/can/transmit.hpp"

#include "hil/can/crc.hpp"

namespace hil::can {

TxResult build_frames(const TransferHeader& header, std::span<const std::uint8_t> payload, TxFrames& out) {
  out.count = 0;
  if (header.priority > kPriorityMax) return TxResult::kBadPriority;
  if (header.source_node_id == 0 || header.source_node_id > kNodeIdMax) return TxResult::kBadNodeId;
  if (payload.size() > kMaxPayloadBytes) return TxResult::kPayloadTooLarge;

  std::uint32_t can_id = 0;
  if (header.kind == TransferKind::kMessage) {
    can_id = make_message_can_id(header.priority, header.data_type_id, header.source_node_id);
  } else {
    if (header.data_type_id > kServiceTypeIdMax) return TxResult::kBadDataTypeId;
    if (header.destination_node_id == 0 || header.destination_node_id > kNodeIdMax) return TxResult::kBadNodeId;
    can_id = make_service_can_id(header.priority, static_cast<std::uint8_t>(header.data_type_id),
                                 header.kind == TransferKind::kRequest, header.destination_node_id, header.source_node_id);
  }
  const std::uint8_t transfer_id = header.transfer_id & kTransferIdMask;

  if (payload.size() <= kFrameMaxDataBytes - 1) {  // single frame: no CRC
    Frame& f = out.frames[0];
    f = Frame{};
    f.id = can_id;
    for (std::size_t i = 0; i < payload.size(); ++i) f.data[i] = payload[i];
    f.data[payload.size()] = make_tail_byte(true, true, false, transfer_id);
    f.len = static_cast<std::uint8_t>(payload.size() + 1);
    out.count = 1;
    return TxResult::kOk;
  }

  // Multi-frame: the stream is the CRC (low byte first) followed by the payload.
  const std::uint16_t crc = transfer_crc(header.data_type_signature, payload);
  const std::size_t stream_size = payload.size() + 2;
  auto stream_byte = [&](std::size_t i) -> std::uint8_t {
    if (i == 0) return static_cast<std::uint8_t>(crc & 0xFFu);
    if (i == 1) return static_cast<std::uint8_t>(crc >> 8);
    return payload[i - 2];
  };
  std::size_t offset = 0;
  bool toggle = false;
  while (offset < stream_size) {
    Frame& f = out.frames[out.count];
    const std::size_t chunk = stream_size - offset < 7 ? stream_size - offset : 7;
    f = Frame{};
    f.id = can_id;
    for (std::size_t i = 0; i < chunk; ++i) f.data[i] = stream_byte(offset + i);
    const bool first = offset == 0;
    offset += chunk;
    const bool last = offset == stream_size;
    f.data[chunk] = make_tail_byte(first, last, toggle, transfer_id);
    f.len = static_cast<std::uint8_t>(chunk + 1);
    toggle = !toggle;
    ++out.count;
  }
  return TxResult::kOk;
}

}  // namespace hil::can
