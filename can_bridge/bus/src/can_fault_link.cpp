#include "hil/can/can_fault_link.hpp"

#include "hil/can/dsdl_types.hpp"

namespace hil::can {

CanFaultLink::CanFaultLink(std::uint64_t seed, std::vector<std::uint8_t> esc_node_ids, std::size_t delay_capacity_frames)
    : seed_(seed),
      esc_node_ids_(std::move(esc_node_ids)),
      status_lost_(esc_node_ids_.size(), 0),
      status_lost_tid_(esc_node_ids_.size(), -1),
      held_(delay_capacity_frames > 0 ? delay_capacity_frames : 1) {}

double CanFaultLink::uniform(std::uint64_t seed, const Frame& f, std::uint64_t salt) {
  // FNV-1a-like over the data, then the splitmix64 finaliser: every input bit reaches every
  // output bit, so nearby frames (consecutive transfer ids) decide independently.
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ salt ^ (static_cast<std::uint64_t>(f.id) << 8) ^ f.len;
  for (int i = 0; i < f.len; ++i) h = (h ^ f.data[i]) * 0x100000001B3ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return static_cast<double>(h >> 11) * 0x1.0p-53;  // 53 bits: exact in a double
}

CanFaultHit CanFaultLink::hit(Frame& f) {
  if (rates_.loss > 0 && uniform(seed_, f, kSaltLoss) < rates_.loss) {
    ++counters_.lost_frames;
    return CanFaultHit::kLost;
  }
  if (rates_.corruption > 0 && f.len > 0 && uniform(seed_, f, kSaltCorruption) < rates_.corruption) {
    f.data[f.len - 1] ^= kTailToggleBit;
    ++counters_.corrupted_frames;
    return CanFaultHit::kCorrupted;
  }
  return CanFaultHit::kNone;
}

void CanFaultLink::send(std::span<const Frame> frames, std::uint64_t now_us, CanBus& bus) {
  for (Frame f : frames) {
    if (hit(f) == CanFaultHit::kLost) continue;
    if (rates_.latency_s > 0) {
      hold(f, now_us + static_cast<std::uint64_t>(rates_.latency_s * 1e6));
      ++counters_.delayed_frames;
    } else {
      bus.send(f);  // a failed send is the bus's count
    }
  }
}

void CanFaultLink::hold(const Frame& frame, std::uint64_t release_us) {
  if (held_count_ == held_.size()) {  // past the capacity: grow, in order (rare; counted)
    std::vector<Held> bigger(held_.size() * 2);
    for (std::size_t k = 0; k < held_count_; ++k) bigger[k] = held_[(held_head_ + k) % held_.size()];
    held_ = std::move(bigger);
    held_head_ = 0;
    ++counters_.delay_queue_grown;
  }
  held_[(held_head_ + held_count_) % held_.size()] = {release_us, frame};
  ++held_count_;
}

void CanFaultLink::release_due(std::uint64_t now_us, CanBus& bus) {
  while (held_count_ > 0 && held_[held_head_].release_us <= now_us) {
    bus.send(held_[held_head_].frame);
    held_head_ = (held_head_ + 1) % held_.size();
    --held_count_;
  }
}

bool CanFaultLink::receive(Frame& f) {
  const CanFaultHit h = hit(f);
  if (h != CanFaultHit::kNone) note_destroyed_status(f);
  return h != CanFaultHit::kLost;
}

void CanFaultLink::note_destroyed_status(const Frame& f) {
  const CanIdFields id = parse_can_id(f.id);
  if (id.kind != TransferKind::kMessage || id.data_type_id != EscStatus::kDataTypeId || f.len == 0) return;
  const int tid = tail_transfer_id(f.data[f.len - 1]);  // the toggle bit flip leaves it
  for (std::size_t i = 0; i < esc_node_ids_.size(); ++i) {
    // One count per transfer: its other frames carry the same transfer id.
    if (id.source_node_id == esc_node_ids_[i] && status_lost_tid_[i] != tid) {
      status_lost_tid_[i] = tid;
      ++status_lost_[i];
    }
  }
}

}  // namespace hil::can
