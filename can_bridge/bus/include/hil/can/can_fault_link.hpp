// Drill CAN faults (docs/drills.md: can_loss, can_corrupt, can_latency) as a small link
// between the codec and the bus, on the bridge's side of it:
//  - a frame is lost, or corrupted (the toggle bit of its tail byte flipped, so a DroneCAN
//    receiver drops the transfer and counts it: wrong toggle or an unexpected start), or
//    passes;
//  - outgoing payload (the commands) is held `latency_s` before it reaches the bus, and
//    leaves in the order it was sent;
//  - a received Status transfer the faults destroyed is counted per ESC, so that the
//    lockstep wait does not wait for a Status that will never come.
// The decision for a frame is a hash of the seed and the frame itself (id, len, data), not a
// random stream, so it does not depend on the order in which the ESCs' frames happen to
// arrive and a lockstep drill is repeatable. Frames the caller passes around the link (the
// lockstep GlobalTimeSync, the simulation's clock rather than payload; NodeStatus; the
// bridge's own echo) are exempt. No allocation or throw on the per-frame path (the delay
// queue is allocated once; it grows, counted, only past its capacity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hil/can/can_bus.hpp"

namespace hil::can {

struct CanFaultRates {
  double loss = 0.0;        // fraction of frames lost, 0..1
  double corruption = 0.0;  // fraction of frames corrupted, 0..1
  double latency_s = 0.0;   // delay of outgoing payload
  bool operator==(const CanFaultRates&) const = default;
};

enum class CanFaultHit : std::uint8_t { kNone, kLost, kCorrupted };

struct CanFaultCounters {
  std::uint64_t lost_frames = 0;
  std::uint64_t corrupted_frames = 0;
  std::uint64_t delayed_frames = 0;
  std::uint64_t delay_queue_grown = 0;  // the delay queue outgrew its capacity (allocated)
};

class CanFaultLink {
 public:
  static constexpr std::uint64_t kSaltLoss = 1, kSaltCorruption = 2;
  static constexpr std::uint8_t kTailToggleBit = 0x20;

  // esc_node_ids: index = rotor, for the lost-Status accounting.
  CanFaultLink(std::uint64_t seed, std::vector<std::uint8_t> esc_node_ids, std::size_t delay_capacity_frames = 4096);

  void set_rates(const CanFaultRates& rates) { rates_ = rates; }
  const CanFaultRates& rates() const { return rates_; }

  // A uniform number in [0, 1) of the seed, the salt and the frame's id, len and data.
  static double uniform(std::uint64_t seed, const Frame& frame, std::uint64_t salt);
  // Decides for one frame at the current rates; a corrupted frame is changed in place.
  CanFaultHit hit(Frame& frame);

  // Outgoing payload at now_us: each frame lost, corrupted or passed; passed frames go to
  // `bus` at once, or (latency) at now_us + latency_s, by release_due.
  void send(std::span<const Frame> frames, std::uint64_t now_us, CanBus& bus);
  // Sends the held frames whose time has come by now_us, oldest first (stops at the first
  // that is not due, so frames never overtake each other).
  void release_due(std::uint64_t now_us, CanBus& bus);
  std::size_t frames_held() const { return held_count_; }

  // A received frame (not this node's own echo): false when the faults lost it (the caller
  // drops it); a corrupted one is changed in place and passed on for the codec to reject.
  bool receive(Frame& frame);
  // Status transfers of the ESC of `rotor` that the faults destroyed (lost or corrupted):
  // one per transfer, however many of its frames were hit.
  std::uint64_t status_lost(std::size_t rotor) const { return status_lost_[rotor]; }

  const CanFaultCounters& counters() const { return counters_; }

 private:
  struct Held {
    std::uint64_t release_us = 0;
    Frame frame;
  };
  void hold(const Frame& frame, std::uint64_t release_us);
  void note_destroyed_status(const Frame& frame);

  std::uint64_t seed_;
  CanFaultRates rates_;
  std::vector<std::uint8_t> esc_node_ids_;
  std::vector<std::uint64_t> status_lost_;
  std::vector<int> status_lost_tid_;  // transfer id of the last destroyed Status; -1 none
  std::vector<Held> held_;            // ring buffer
  std::size_t held_head_ = 0, held_count_ = 0;
  CanFaultCounters counters_;
};

}  // namespace hil::can
