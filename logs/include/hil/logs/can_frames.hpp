// The CAN bus in a run log (topic hil/can_frames, type hil::msg::CanFrameBatch; written by
// hil-can-bridge, docs/dronecan.md "Recording"): how many frames the log holds and what it
// lacks, for `hil log info` and the run summary.
#pragma once

#include <cstdint>
#include <string>

namespace hil::logs {

struct CanFramesSummary {
  bool present = false;  // the log has CAN frame batches
  std::uint64_t batches = 0;
  std::uint64_t frames = 0;
  std::uint64_t undecodable_batches = 0;
  // Counted by the bridge (CanFrameBatch::frames_not_recorded, the highest value of each
  // bridge process): failed DDS writes, socket overruns, its queue full before recording.
  std::uint64_t frames_not_recorded = 0;
  // Batches the log lacks by their sequence numbers (e.g. published while the recorder was
  // down): their frames are not counted anywhere else.
  std::uint64_t batches_missing = 0;
  std::uint64_t bridge_processes = 0;  // sequences starting again from 0 (a restarted bridge)
  std::uint64_t stamps_backwards = 0;  // frames stamped before the frame before them (0 in bus order)
};

// Throws LogError (from RunLogReader::open) when the file cannot be read as a run log.
CanFramesSummary summarize_can_frames(const std::string& log_path, const std::string& topic = "hil/can_frames");

}  // namespace hil::logs
