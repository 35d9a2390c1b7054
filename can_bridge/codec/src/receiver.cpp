#include "hil/can/receiver.hpp"

#include "hil/can/crc.hpp"

namespace hil::can {

const char* to_string(RxResult result) {
  switch (result) {
    case RxResult::kTransferComplete: return "transfer_complete";
    case RxResult::kFrameAccepted: return "frame_accepted";
    case RxResult::kMissingTail: return "missing_tail";
    case RxResult::kBadLength: return "bad_length";
    case RxResult::kAnonymous: return "anonymous";
    case RxResult::kBadHeader: return "bad_header";
    case RxResult::kNotForUs: return "not_for_us";
    case RxResult::kUnknownType: return "unknown_type";
    case RxResult::kMissingStart: return "missing_start";
    case RxResult::kWrongToggle: return "wrong_toggle";
    case RxResult::kUnexpectedTransferId: return "unexpected_transfer_id";
    case RxResult::kTimeout: return "timeout";
    case RxResult::kShortFirstFrame: return "short_first_frame";
    case RxResult::kOversize: return "oversize";
    case RxResult::kBadCrc: return "bad_crc";
    case RxResult::kNoFreeSlot: return "no_free_slot";
  }
  return "?";
}

std::uint64_t RxCounters::dropped() const {
  return missing_tail + bad_length + anonymous + bad_header + not_for_us + unknown_type + missing_start + wrong_toggle +
         unexpected_transfer_id + timeout + short_first_frame + oversize + bad_crc + no_free_slot;
}

std::uint64_t RxCounters::errors() const {
  return missing_tail + bad_length + bad_header + missing_start + wrong_toggle + unexpected_transfer_id + timeout +
         short_first_frame + oversize + bad_crc + no_free_slot;
}

std::uint64_t RxCounters::ignored() const { return not_for_us + unknown_type + anonymous; }

std::uint64_t RxCounters::of(RxResult result) const {
  switch (result) {
    case RxResult::kTransferComplete: return transfers_completed;
    case RxResult::kFrameAccepted: return frames_accepted - transfers_completed;
    case RxResult::kMissingTail: return missing_tail;
    case RxResult::kBadLength: return bad_length;
    case RxResult::kAnonymous: return anonymous;
    case RxResult::kBadHeader: return bad_header;
    case RxResult::kNotForUs: return not_for_us;
    case RxResult::kUnknownType: return unknown_type;
    case RxResult::kMissingStart: return missing_start;
    case RxResult::kWrongToggle: return wrong_toggle;
    case RxResult::kUnexpectedTransferId: return unexpected_transfer_id;
    case RxResult::kTimeout: return timeout;
    case RxResult::kShortFirstFrame: return short_first_frame;
    case RxResult::kOversize: return oversize;
    case RxResult::kBadCrc: return bad_crc;
    case RxResult::kNoFreeSlot: return no_free_slot;
  }
  return 0;
}

bool Receiver::add_type(const AcceptedType& type) {
  if (type_count_ >= kMaxAcceptedTypes || type.max_payload_bytes > kMaxPayloadBytes) return false;
  if (type.kind != TransferKind::kMessage && type.data_type_id > kServiceTypeIdMax) return false;
  if (find_type(type.kind, type.data_type_id) != nullptr) return false;
  types_[type_count_++] = type;
  return true;
}

std::size_t Receiver::slots_in_use() const {
  std::size_t n = 0;
  for (const Slot& s : slots_) n += s.in_use ? 1 : 0;
  return n;
}

RxResult Receiver::drop(RxResult reason) {
  switch (reason) {
    case RxResult::kMissingTail: ++counters_.missing_tail; break;
    case RxResult::kBadLength: ++counters_.bad_length; break;
    case RxResult::kAnonymous: ++counters_.anonymous; break;
    case RxResult::kBadHeader: ++counters_.bad_header; break;
    case RxResult::kNotForUs: ++counters_.not_for_us; break;
    case RxResult::kUnknownType: ++counters_.unknown_type; break;
    case RxResult::kMissingStart: ++counters_.missing_start; break;
    case RxResult::kWrongToggle: ++counters_.wrong_toggle; break;
    case RxResult::kUnexpectedTransferId: ++counters_.unexpected_transfer_id; break;
    case RxResult::kTimeout: ++counters_.timeout; break;
    case RxResult::kShortFirstFrame: ++counters_.short_first_frame; break;
    case RxResult::kOversize: ++counters_.oversize; break;
    case RxResult::kBadCrc: ++counters_.bad_crc; break;
    case RxResult::kNoFreeSlot: ++counters_.no_free_slot; break;
    case RxResult::kTransferComplete:
    case RxResult::kFrameAccepted: break;  // not drops
  }
  return reason;
}

const AcceptedType* Receiver::find_type(TransferKind kind, std::uint16_t data_type_id) const {
  for (std::size_t i = 0; i < type_count_; ++i) {
    if (types_[i].kind == kind && types_[i].data_type_id == data_type_id) return &types_[i];
  }
  return nullptr;
}

Receiver::Slot* Receiver::find_slot(TransferKind kind, std::uint16_t data_type_id, std::uint8_t source,
                                    std::uint8_t destination) {
  for (Slot& s : slots_) {
    if (s.in_use && s.kind == kind && s.data_type_id == data_type_id && s.source_node_id == source &&
        s.destination_node_id == destination) {
      return &s;
    }
  }
  return nullptr;
}

bool Receiver::stale(const Slot& slot, std::uint64_t now_us) {
  const std::uint64_t gap_us = now_us > slot.last_frame_us ? now_us - slot.last_frame_us : 0;
  return gap_us > kTransferTimeoutUs;
}

Receiver::Slot* Receiver::allocate_slot(std::uint64_t now_us) {
  for (Slot& s : slots_) {
    if (!s.in_use) return &s;
  }
  for (Slot& s : slots_) {  // all busy: reuse one that timed out
    if (stale(s, now_us)) {
      ++counters_.transfers_abandoned;
      s.in_use = false;
      return &s;
    }
  }
  return nullptr;
}

void Receiver::release_stale(std::uint64_t now_us) {
  for (Slot& s : slots_) {
    if (s.in_use && stale(s, now_us)) {
      s.in_use = false;
      ++counters_.transfers_abandoned;
    }
  }
}

// The steps of accept(), inline here: this is the receive path of every node on the bus.

// A single-frame transfer: complete at once.
inline RxResult Receiver::accept_single(const CanIdFields& id, const AcceptedType& type, Slot* slot, const Frame& frame,
                                        std::uint8_t transfer_id, std::uint64_t timestamp_us, Transfer& out) {
  const std::size_t data_bytes = frame.len - 1u;  // bytes before the tail
  if (data_bytes > type.max_payload_bytes) return drop(RxResult::kOversize);
  if (slot != nullptr) {  // a new transfer from the same sender: the old one is dead
    slot->in_use = false;
    ++counters_.transfers_abandoned;
  }
  out.kind = id.kind;
  out.data_type_id = id.data_type_id;
  out.source_node_id = id.source_node_id;
  out.destination_node_id = id.destination_node_id;
  out.priority = id.priority;
  out.transfer_id = transfer_id;
  out.timestamp_us = timestamp_us;
  out.payload_size = static_cast<std::uint16_t>(data_bytes);
  for (std::size_t i = 0; i < data_bytes; ++i) out.payload[i] = frame.data[i];
  ++counters_.frames_accepted;
  ++counters_.transfers_completed;
  return RxResult::kTransferComplete;
}

// First frame of a multi-frame transfer: CRC (low byte first), then payload, into a slot.
inline RxResult Receiver::accept_first(const CanIdFields& id, const AcceptedType& type, Slot* slot, const Frame& frame,
                                       std::uint8_t transfer_id, std::uint64_t timestamp_us) {
  if (frame.len < 4) return drop(RxResult::kShortFirstFrame);
  const std::size_t payload_bytes = frame.len - 3u;  // before: CRC; after: the tail
  if (payload_bytes > type.max_payload_bytes) return drop(RxResult::kOversize);
  if (slot != nullptr) {
    ++counters_.transfers_abandoned;  // restarted in place
  } else {
    slot = allocate_slot(timestamp_us);
    if (slot == nullptr) return drop(RxResult::kNoFreeSlot);
  }
  slot->in_use = true;
  slot->kind = id.kind;
  slot->data_type_id = id.data_type_id;
  slot->source_node_id = id.source_node_id;
  slot->destination_node_id = id.destination_node_id;
  slot->priority = id.priority;
  slot->transfer_id = transfer_id;
  slot->next_toggle = true;
  slot->crc_expected = static_cast<std::uint16_t>(frame.data[0] | frame.data[1] << 8);
  slot->first_frame_us = timestamp_us;
  slot->last_frame_us = timestamp_us;
  for (std::size_t i = 0; i < payload_bytes; ++i) slot->payload[i] = frame.data[2 + i];
  slot->payload_size = static_cast<std::uint16_t>(payload_bytes);
  slot->crc_running = crc16_add(crc16_add_signature(kCrc16Initial, type.data_type_signature), {frame.data + 2, payload_bytes});
  ++counters_.frames_accepted;
  return RxResult::kFrameAccepted;
}

// Continuation or last frame of the transfer in `slot` (nullptr: none started).
inline RxResult Receiver::accept_next(const AcceptedType& type, Slot* slot, const Frame& frame, std::uint64_t timestamp_us,
                                      Transfer& out) {
  const std::uint8_t tail = frame.data[frame.len - 1];
  const std::size_t data_bytes = frame.len - 1u;  // bytes before the tail
  if (slot == nullptr) return drop(RxResult::kMissingStart);
  if (stale(*slot, timestamp_us)) {
    slot->in_use = false;
    return drop(RxResult::kTimeout);
  }
  if (tail_transfer_id(tail) != slot->transfer_id) return drop(RxResult::kUnexpectedTransferId);
  if (tail_toggle(tail) != slot->next_toggle) return drop(RxResult::kWrongToggle);
  if (slot->payload_size + data_bytes > type.max_payload_bytes) {
    slot->in_use = false;
    return drop(RxResult::kOversize);
  }
  for (std::size_t i = 0; i < data_bytes; ++i) slot->payload[slot->payload_size + i] = frame.data[i];
  slot->payload_size = static_cast<std::uint16_t>(slot->payload_size + data_bytes);
  slot->crc_running = crc16_add(slot->crc_running, {frame.data, data_bytes});
  slot->last_frame_us = timestamp_us;
  slot->next_toggle = !slot->next_toggle;

  if (!tail_end_of_transfer(tail)) {
    ++counters_.frames_accepted;
    return RxResult::kFrameAccepted;
  }
  slot->in_use = false;
  if (slot->crc_running != slot->crc_expected) return drop(RxResult::kBadCrc);
  out.kind = slot->kind;
  out.data_type_id = slot->data_type_id;
  out.source_node_id = slot->source_node_id;
  out.destination_node_id = slot->destination_node_id;
  out.priority = slot->priority;
  out.transfer_id = slot->transfer_id;
  out.timestamp_us = slot->first_frame_us;
  out.payload_size = slot->payload_size;
  for (std::size_t i = 0; i < slot->payload_size; ++i) out.payload[i] = slot->payload[i];
  ++counters_.frames_accepted;
  ++counters_.transfers_completed;
  return RxResult::kTransferComplete;
}

RxResult Receiver::accept(const Frame& frame, std::uint64_t timestamp_us, Transfer& out) {
  ++counters_.frames;
  if (frame.len == 0) return drop(RxResult::kMissingTail);
  if (frame.len > kFrameMaxDataBytes) return drop(RxResult::kBadLength);

  const CanIdFields id = parse_can_id(frame.id);
  if (id.kind == TransferKind::kMessage) {
    if (id.source_node_id == 0) return drop(RxResult::kAnonymous);
  } else {
    if (id.source_node_id == 0 || id.destination_node_id == 0) return drop(RxResult::kBadHeader);
    if (local_node_id_ != 0 && id.destination_node_id != local_node_id_) return drop(RxResult::kNotForUs);
  }
  const AcceptedType* type = find_type(id.kind, id.data_type_id);
  if (type == nullptr) return drop(RxResult::kUnknownType);

  const std::uint8_t tail = frame.data[frame.len - 1];
  Slot* slot = find_slot(id.kind, id.data_type_id, id.source_node_id, id.destination_node_id);
  if (tail_start_of_transfer(tail)) {
    if (tail_toggle(tail)) return drop(RxResult::kWrongToggle);
    if (tail_end_of_transfer(tail)) return accept_single(id, *type, slot, frame, tail_transfer_id(tail), timestamp_us, out);
    return accept_first(id, *type, slot, frame, tail_transfer_id(tail), timestamp_us);
  }
  return accept_next(*type, slot, frame, timestamp_us, out);
}

}  // namespace hil::can
