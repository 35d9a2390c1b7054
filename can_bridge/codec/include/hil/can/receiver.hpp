// Receive side: frames in, complete transfers out. Fixed memory: kSlotCount reassembly slots
// and kMaxAcceptedTypes configured types; accept() never allocates, throws or reads out of bounds,
// whatever the frame.
//
// Rules (v0 spec, "CAN bus transport layer", transfer reception; libcanard v0
// canardHandleRxFrame where it is stricter or clearer, as noted):
//  - Single-frame transfers (SOT and EOT set) need no slot; they are delivered at once.
//  - A multi-frame transfer takes a slot keyed by (kind, data type id, source, destination) on its
//    SOT frame and frees it on its EOT frame (delivered if the CRC matches), or on an error.
//  - Toggle is 0 on every SOT frame and alternates after it; each later frame carries the SOT's
//    transfer id.
//  - Transfer timeout 2 s (libcanard TRANSFER_TIMEOUT_USEC): a slot whose previous frame is more
//    than 2 s older than the arriving frame is reset. (A timestamp that goes backwards counts as a
//    gap of 0.)
//  - A new SOT for a key with a transfer in progress abandons the old transfer (counted).
//  - Anonymous frames (source 0) are dropped; service frames not addressed to local_node_id are
//    dropped unless local_node_id is 0 (monitor mode: every destination).
//
// Counters: every frame given to accept() increments `frames` and exactly one of
// `frames_accepted` (consumed into a transfer, the completing frame included) or one drop reason,
// so frames == frames_accepted + dropped(). Transfer events are counted separately:
// `transfers_completed` (accept() returned kTransferComplete) and `transfers_abandoned` (a partial
// transfer replaced by a new SOT, or its stale slot reused or freed by release_stale()).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hil/can/dsdl_types.hpp"
#include "hil/can/frame.hpp"

namespace hil::can {

inline constexpr std::uint64_t kTransferTimeoutUs = 2'000'000;

// A type the receiver accepts (message, service request or service response).
struct AcceptedType {
  TransferKind kind = TransferKind::kMessage;
  std::uint16_t data_type_id = 0;
  std::uint64_t data_type_signature = 0;
  std::uint16_t max_payload_bytes = 0;  // <= kMaxPayloadBytes
};

template <typename T>
constexpr AcceptedType accepted_type_of() {
  return {T::kKind, T::kDataTypeId, T::kSignature, static_cast<std::uint16_t>(T::kMaxPayloadBytes)};
}

struct Transfer {
  TransferKind kind = TransferKind::kMessage;
  std::uint16_t data_type_id = 0;
  std::uint8_t source_node_id = 0;
  std::uint8_t destination_node_id = 0;  // 0 for messages
  std::uint8_t priority = 0;             // of the first frame
  std::uint8_t transfer_id = 0;
  std::uint64_t timestamp_us = 0;  // of the first frame
  std::uint16_t payload_size = 0;
  std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  std::span<const std::uint8_t> payload_view() const { return {payload.data(), payload_size}; }
};

enum class RxResult : std::uint8_t {
  kTransferComplete,  // `out` holds a transfer
  kFrameAccepted,     // part of a transfer in progress
  // Drops (one counter each):
  kMissingTail,           // len 0: no tail byte
  kBadLength,             // len > 8
  kAnonymous,             // message from node 0
  kBadHeader,             // service frame with source or destination 0
  kNotForUs,              // service frame for another node (local_node_id != 0)
  kUnknownType,           // (kind, data type id) not configured
  kMissingStart,          // non-SOT frame with no transfer in progress
  kWrongToggle,           // toggle bit not the expected one (SOT frames: must be 0)
  kUnexpectedTransferId,  // non-SOT frame whose transfer id is not the transfer in progress
  kTimeout,               // non-SOT frame > 2 s after the previous frame: slot reset
  kShortFirstFrame,       // multi-frame SOT frame too short for CRC + 1 byte (len < 4)
  kOversize,              // payload above the type's max_payload_bytes: slot reset
  kBadCrc,                // EOT frame completing a transfer whose CRC does not match: slot reset
  kNoFreeSlot,            // multi-frame SOT while every slot holds a live transfer
};
inline constexpr std::size_t kRxResultCount = static_cast<std::size_t>(RxResult::kNoFreeSlot) + 1;

const char* to_string(RxResult result);

// A drop that is a reception error (RxCounters::errors()), not a sound frame meant for
// someone else (not_for_us, unknown_type, anonymous) nor a success.
constexpr bool is_receive_error(RxResult result) {
  switch (result) {
    case RxResult::kTransferComplete:
    case RxResult::kFrameAccepted:
    case RxResult::kNotForUs:
    case RxResult::kUnknownType:
    case RxResult::kAnonymous: return false;
    default: return true;
  }
}

struct RxCounters {
  std::uint64_t frames = 0;
  std::uint64_t frames_accepted = 0;
  std::uint64_t transfers_completed = 0;
  std::uint64_t transfers_abandoned = 0;
  // Drop reasons:
  std::uint64_t missing_tail = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t anonymous = 0;
  std::uint64_t bad_header = 0;
  std::uint64_t not_for_us = 0;
  std::uint64_t unknown_type = 0;
  std::uint64_t missing_start = 0;
  std::uint64_t wrong_toggle = 0;
  std::uint64_t unexpected_transfer_id = 0;
  std::uint64_t timeout = 0;
  std::uint64_t short_first_frame = 0;
  std::uint64_t oversize = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t no_free_slot = 0;

  std::uint64_t dropped() const;
  // The drops that are reception errors: a damaged, incomplete or out-of-order frame or
  // transfer (what a node reports as its own errors, e.g. esc.Status.error_count).
  std::uint64_t errors() const;
  // The drops of sound frames that are simply not for this node: service frames addressed to
  // another node, types it does not handle, anonymous messages. errors() + ignored() == dropped().
  std::uint64_t ignored() const;
  // Frames that got this result (kTransferComplete: transfers_completed; kFrameAccepted: frames
  // accepted without completing a transfer).
  std::uint64_t of(RxResult result) const;
};

class Receiver {
 public:
  using Result = RxResult;
  static constexpr std::size_t kSlotCount = 32;
  static constexpr std::size_t kMaxAcceptedTypes = 16;

  // local_node_id 1..127: accept service frames addressed to it only; 0: any destination.
  explicit Receiver(std::uint8_t local_node_id = 0) : local_node_id_(local_node_id) {}

  // False if the table is full, the (kind, id) is already there, max_payload_bytes exceeds
  // kMaxPayloadBytes or a service id exceeds 255.
  bool add_type(const AcceptedType& type);
  template <typename T>
  bool add_type() {
    return add_type(accepted_type_of<T>());
  }

  // One received frame at `timestamp_us` (monotonic). On kTransferComplete `out` holds the
  // transfer; otherwise `out` is untouched.
  RxResult accept(const Frame& frame, std::uint64_t timestamp_us, Transfer& out);

  // Frees slots whose last frame is more than 2 s before now_us (counted as abandoned).
  void release_stale(std::uint64_t now_us);

  const RxCounters& counters() const { return counters_; }
  void reset_counters() { counters_ = {}; }
  std::size_t slots_in_use() const;
  std::uint8_t local_node_id() const { return local_node_id_; }
  void set_local_node_id(std::uint8_t id) { local_node_id_ = id; }  // a node given a new id (param node_id)

 private:
  struct Slot {
    bool in_use = false;
    TransferKind kind = TransferKind::kMessage;
    std::uint16_t data_type_id = 0;
    std::uint8_t source_node_id = 0;
    std::uint8_t destination_node_id = 0;
    std::uint8_t priority = 0;
    std::uint8_t transfer_id = 0;
    bool next_toggle = false;
    std::uint16_t crc_expected = 0;
    std::uint16_t crc_running = 0;
    std::uint64_t first_frame_us = 0;
    std::uint64_t last_frame_us = 0;
    std::uint16_t payload_size = 0;
    std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  };

  RxResult drop(RxResult reason);
  const AcceptedType* find_type(TransferKind kind, std::uint16_t data_type_id) const;
  Slot* find_slot(TransferKind kind, std::uint16_t data_type_id, std::uint8_t source, std::uint8_t destination);
  Slot* allocate_slot(std::uint64_t now_us);
  static bool stale(const Slot& slot, std::uint64_t now_us);
  // The branches of accept() by the tail byte (receiver.cpp).
  RxResult accept_single(const CanIdFields& id, const AcceptedType& type, Slot* slot, const Frame& frame, std::uint8_t transfer_id,
                         std::uint64_t timestamp_us, Transfer& out);
  RxResult accept_first(const CanIdFields& id, const AcceptedType& type, Slot* slot, const Frame& frame, std::uint8_t transfer_id,
                        std::uint64_t timestamp_us);
  RxResult accept_next(const AcceptedType& type, Slot* slot, const Frame& frame, std::uint64_t timestamp_us, Transfer& out);

  std::uint8_t local_node_id_ = 0;
  std::array<AcceptedType, kMaxAcceptedTypes> types_{};
  std::size_t type_count_ = 0;
  std::array<Slot, kSlotCount> slots_{};
  RxCounters counters_{};
};

}  // namespace hil::can
