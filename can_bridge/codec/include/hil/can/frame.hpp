// Classic CAN frames and the DroneCAN (UAVCAN v0) transport header: the 29-bit CAN ID and
// the tail byte. Source: UAVCAN v0 specification, chapter 4 "CAN bus transport layer"
// (ID field layout, tail byte), the same layout libcanard (v0) builds in canard.c.
//
// Message frame ID:  priority[28:24] | message type id[23:8] | service_not_message[7]=0 | source[6:0]
// Service frame ID:  priority[28:24] | service type id[23:16] | request_not_response[15]
//                    | destination[14:8] | service_not_message[7]=1 | source[6:0]
// Anonymous messages (source 0) carry a discriminator in [23:10]; this codec never sends them and
// the receiver drops them (counted).
// Tail byte:         start_of_transfer[7] | end_of_transfer[6] | toggle[5] | transfer_id[4:0]
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::can {

inline constexpr std::size_t kFrameMaxDataBytes = 8;      // classic CAN
inline constexpr std::uint32_t kCanIdMask = 0x1FFFFFFFu;  // 29-bit extended id
inline constexpr std::uint8_t kNodeIdMax = 127;           // 7-bit node id; 0 = anonymous
inline constexpr std::uint8_t kPriorityMax = 31;          // 5 bits, 0 = highest
inline constexpr std::uint8_t kTransferIdMask = 31;       // 5-bit transfer id, wraps
inline constexpr std::uint16_t kServiceTypeIdMax = 255;   // 8-bit service type id

// libcanard v0 names (CANARD_TRANSFER_PRIORITY_*).
inline constexpr std::uint8_t kPriorityHighest = 0;
inline constexpr std::uint8_t kPriorityHigh = 8;
inline constexpr std::uint8_t kPriorityMedium = 16;
inline constexpr std::uint8_t kPriorityLow = 24;
inline constexpr std::uint8_t kPriorityLowest = 31;

inline constexpr std::uint32_t kStandardCanIdMask = 0x7FFu;  // 11-bit standard id

// One classic CAN data frame, the one shape a frame has from the codec to the bus and into
// the run log's recorder (only the DDS message hil::msg::CanFrame is another). `id` is the
// bare identifier: a bus (hil/can/can_bus.hpp) strips CAN_EFF_FLAG into `extended` and
// never passes RTR or error frames. The codec reads id, len and data only; the receive
// fields are written by a bus and ignored by send().
struct Frame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;  // 0..8
  std::uint8_t data[kFrameMaxDataBytes] = {};
  bool extended = true;  // 29-bit id (every DroneCAN frame); false: 11-bit standard id
  // Receive: sent by this very endpoint and echoed back in bus order (receive own messages;
  // the kernel's MSG_CONFIRM).
  bool own = false;
  // Receive: the bus's stamp of the frame (SocketCAN: kernel receive time, CLOCK_REALTIME
  // in us since the epoch, as candump -t a logs it; in-memory bus: its clock).
  std::uint64_t timestamp_us = 0;
};

enum class TransferKind : std::uint8_t { kMessage, kRequest, kResponse };

constexpr std::uint32_t make_message_can_id(std::uint8_t priority, std::uint16_t message_type_id, std::uint8_t source_node_id) {
  return (std::uint32_t{priority} & 0x1Fu) << 24 | std::uint32_t{message_type_id} << 8 | (std::uint32_t{source_node_id} & 0x7Fu);
}

constexpr std::uint32_t make_service_can_id(std::uint8_t priority, std::uint8_t service_type_id, bool request_not_response,
                                            std::uint8_t destination_node_id, std::uint8_t source_node_id) {
  return (std::uint32_t{priority} & 0x1Fu) << 24 | std::uint32_t{service_type_id} << 16 | (request_not_response ? 1u : 0u) << 15 |
         (std::uint32_t{destination_node_id} & 0x7Fu) << 8 | 1u << 7 | (std::uint32_t{source_node_id} & 0x7Fu);
}

// The header fields of a CAN id. For messages destination_node_id is 0; for an anonymous
// message (source 0) data_type_id still holds bits [23:8] (discriminator included).
struct CanIdFields {
  TransferKind kind = TransferKind::kMessage;
  std::uint8_t priority = 0;
  std::uint16_t data_type_id = 0;
  std::uint8_t source_node_id = 0;
  std::uint8_t destination_node_id = 0;
};

constexpr CanIdFields parse_can_id(std::uint32_t can_id) {
  can_id &= kCanIdMask;
  CanIdFields f;
  f.priority = static_cast<std::uint8_t>(can_id >> 24 & 0x1Fu);
  f.source_node_id = static_cast<std::uint8_t>(can_id & 0x7Fu);
  if ((can_id & (1u << 7)) == 0) {
    f.kind = TransferKind::kMessage;
    f.data_type_id = static_cast<std::uint16_t>(can_id >> 8 & 0xFFFFu);
  } else {
    f.kind = (can_id & (1u << 15)) != 0 ? TransferKind::kRequest : TransferKind::kResponse;
    f.data_type_id = static_cast<std::uint16_t>(can_id >> 16 & 0xFFu);
    f.destination_node_id = static_cast<std::uint8_t>(can_id >> 8 & 0x7Fu);
  }
  return f;
}

constexpr std::uint8_t make_tail_byte(bool start_of_transfer, bool end_of_transfer, bool toggle, std::uint8_t transfer_id) {
  return static_cast<std::uint8_t>((start_of_transfer ? 0x80u : 0u) | (end_of_transfer ? 0x40u : 0u) | (toggle ? 0x20u : 0u) |
                                   (transfer_id & kTransferIdMask));
}
constexpr bool tail_start_of_transfer(std::uint8_t tail) { return (tail & 0x80u) != 0; }
constexpr bool tail_end_of_transfer(std::uint8_t tail) { return (tail & 0x40u) != 0; }
constexpr bool tail_toggle(std::uint8_t tail) { return (tail & 0x20u) != 0; }
constexpr std::uint8_t tail_transfer_id(std::uint8_t tail) { return tail & kTransferIdMask; }

// The transfer id a sender uses next (5 bits, wraps 31 -> 0).
constexpr std::uint8_t next_transfer_id(std::uint8_t transfer_id) {
  return static_cast<std::uint8_t>((transfer_id + 1u) & kTransferIdMask);
}

}  // namespace hil::can
