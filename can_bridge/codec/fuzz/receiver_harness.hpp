// Shared by the libFuzzer target (fuzz_receiver.cpp) and the bounded fuzz test
// (tests/test_fuzz.cpp): turns arbitrary bytes into frames, feeds a receiver that accepts every
// codec type, decodes whatever completes, and checks the counter invariants.
//
// Input: records of 15 bytes (a short tail is ignored):
//   [0]     bit 7 set: [0..3] is a raw little-endian id (29 bits used);
//           bit 7 clear: the id is built for accepted type [1] % 8, priority [0] & 31,
//           source [2] & 127 (0 allowed: anonymous), destination [3] & 127
//   [4]     len (any value: > 8 must be rejected)
//   [5..12] data
//   [13..14] time step, little endian, in units of 64 us (0..4.2 s: crosses the 2 s timeout)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/can/codec.hpp"

namespace hil::can::fuzz {

inline constexpr std::size_t kRecordBytes = 15;

inline constexpr std::array<AcceptedType, 8> kTypes{
    accepted_type_of<RawCommand>(),         accepted_type_of<RPMCommand>(),         accepted_type_of<EscStatus>(),
    accepted_type_of<EscStatusExtended>(),  accepted_type_of<NodeStatus>(),         accepted_type_of<GlobalTimeSync>(),
    accepted_type_of<GetNodeInfoRequest>(), accepted_type_of<GetNodeInfoResponse>()};

inline Receiver make_receiver(std::uint8_t local_node_id) {
  Receiver rx(local_node_id);
  for (const AcceptedType& t : kTypes) rx.add_type(t);
  return rx;
}

inline std::uint32_t id_for(const AcceptedType& t, std::uint8_t priority, std::uint8_t source, std::uint8_t destination) {
  if (t.kind == TransferKind::kMessage) return make_message_can_id(priority, t.data_type_id, source);
  return make_service_can_id(priority, static_cast<std::uint8_t>(t.data_type_id), t.kind == TransferKind::kRequest, destination,
                             source);
}

// Decodes a completed transfer as its type; returns false if the transfer itself is inconsistent
// (a decode failure is fine: payloads can be garbage that passed a CRC or a single frame).
inline bool check_transfer(const Transfer& t) {
  const AcceptedType* type = nullptr;
  for (const AcceptedType& a : kTypes) {
    if (a.kind == t.kind && a.data_type_id == t.data_type_id) type = &a;
  }
  if (type == nullptr || t.payload_size > type->max_payload_bytes || t.source_node_id == 0 || t.source_node_id > kNodeIdMax ||
      t.transfer_id > kTransferIdMask || t.priority > kPriorityMax) {
    return false;
  }
  if (t.kind != TransferKind::kMessage && (t.destination_node_id == 0 || t.destination_node_id > kNodeIdMax)) return false;
  const auto p = t.payload_view();
  switch (t.data_type_id) {
    case RawCommand::kDataTypeId: {
      RawCommand v;
      (void)decode(p, v);
      break;
    }
    case RPMCommand::kDataTypeId: {
      RPMCommand v;
      (void)decode(p, v);
      break;
    }
    case EscStatus::kDataTypeId: {
      EscStatus v;
      (void)decode(p, v);
      break;
    }
    case EscStatusExtended::kDataTypeId: {
      EscStatusExtended v;
      (void)decode(p, v);
      break;
    }
    case NodeStatus::kDataTypeId: {
      NodeStatus v;
      (void)decode(p, v);
      break;
    }
    case GlobalTimeSync::kDataTypeId: {
      GlobalTimeSync v;
      (void)decode(p, v);
      break;
    }
    case GetNodeInfoResponse::kDataTypeId:
      if (t.kind == TransferKind::kRequest) {
        GetNodeInfoRequest v;
        (void)decode(p, v);
      } else {
        GetNodeInfoResponse v;
        (void)decode(p, v);
      }
      break;
    default: return false;
  }
  return true;
}

// Feeds frames and tallies the results; check() verifies the counters against the tally.
class Harness {
 public:
  explicit Harness(std::uint8_t local_node_id = 0) : rx_(make_receiver(local_node_id)) {}

  // False if an invariant broke on this frame.
  bool feed(const Frame& frame, std::uint64_t timestamp_us) {
    const RxResult r = rx_.accept(frame, timestamp_us, out_);
    const auto index = static_cast<std::size_t>(r);
    if (index >= kRxResultCount) return false;
    ++tally_[index];
    ++frames_;
    if (r == RxResult::kTransferComplete && !check_transfer(out_)) return false;
    return rx_.slots_in_use() <= Receiver::kSlotCount;
  }

  bool feed_bytes(std::span<const std::uint8_t> input) {
    for (std::size_t at = 0; at + kRecordBytes <= input.size(); at += kRecordBytes) {
      const std::uint8_t* r = input.data() + at;
      Frame f;
      if ((r[0] & 0x80u) != 0) {
        f.id = static_cast<std::uint32_t>(r[0] | r[1] << 8 | r[2] << 16 | static_cast<std::uint32_t>(r[3]) << 24) & kCanIdMask;
      } else {
        f.id = id_for(kTypes[r[1] % kTypes.size()], r[0] & 0x1Fu, r[2] & 0x7Fu, r[3] & 0x7Fu);
      }
      f.len = r[4];
      for (std::size_t i = 0; i < kFrameMaxDataBytes; ++i) f.data[i] = r[5 + i];
      now_us_ += 64u * static_cast<std::uint64_t>(r[13] | r[14] << 8);
      if (!feed(f, now_us_)) return false;
    }
    return check();
  }

  bool check() const {
    const RxCounters& c = rx_.counters();
    if (c.frames != frames_ || c.frames != c.frames_accepted + c.dropped()) return false;
    if (c.transfers_completed > c.frames_accepted) return false;
    for (std::size_t i = 0; i < kRxResultCount; ++i) {
      if (c.of(static_cast<RxResult>(i)) != tally_[i]) return false;
    }
    return true;
  }

  const Receiver& receiver() const { return rx_; }
  Receiver& receiver() { return rx_; }
  const Transfer& last_transfer() const { return out_; }
  std::uint64_t tally(RxResult r) const { return tally_[static_cast<std::size_t>(r)]; }

 private:
  Receiver rx_;
  Transfer out_;
  std::array<std::uint64_t, kRxResultCount> tally_{};
  std::uint64_t frames_ = 0;
  std::uint64_t now_us_ = 0;
};

}  // namespace hil::can::fuzz
