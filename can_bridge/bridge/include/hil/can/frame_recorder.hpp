// The bus as the run log keeps it (hil/can_frames, docs/dronecan.md "Recording"): every
// frame once, in the order the bridge's socket received it (its own frames as their echo),
// stamped with the kernel's receive time, cut into batches of at most kBatchFrames (the
// bound of idl/CanFrames.idl). A stamp never goes back: one that does (a step of the
// wall clock) is raised to the one before and counted, so a candump export replays in bus
// order with canplayer. Batches wait in a bounded queue until they are published; a frame
// that finds it full is counted, never silently lost. Pure logic, no DDS.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "hil/can/frame.hpp"

namespace hil::can {

class FrameRecorder {
 public:
  static constexpr std::size_t kBatchFrames = 256;

  explicit FrameRecorder(std::size_t max_queued_batches = 4096) : max_queued_(max_queued_batches) {}

  // One frame as the bus delivered it: Frame::timestamp_us its bus time, Frame::own sent by
  // the bridge (kept as the recorded frame's tx), Frame::extended its id format.
  void record(const Frame& frame);

  // Complete batches (kBatchFrames each) waiting to be published, oldest first.
  std::size_t full_batches() const { return full_.size(); }
  bool pop_full(std::vector<Frame>& out);
  // Ends the batch being filled (possibly empty) and hands it out: a tick's last batch.
  void pop_current(std::vector<Frame>& out);

  std::uint64_t frames_recorded() const { return recorded_; }
  std::uint64_t frames_dropped() const { return dropped_; }  // the queue was full
  std::uint64_t stamps_raised() const { return raised_; }    // stamps that went backwards

 private:
  std::size_t max_queued_;
  std::deque<std::vector<Frame>> full_;
  std::vector<Frame> current_;
  std::uint64_t last_us_ = 0;
  std::uint64_t recorded_ = 0, dropped_ = 0, raised_ = 0;
};

}  // namespace hil::can
