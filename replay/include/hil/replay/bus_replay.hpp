// Bus replay (`hil replay RUN --can`, docs/replay.md "Bus replay"): the CAN frames a HIL run
// recorded (hil/can_frames) read back in bus order, and sent on a SocketCAN interface at the
// pace of their recorded stamps. The command (cli/bus_replay_command.cpp) checks the options,
// moves into the vcan sandbox when this kernel has no SocketCAN, opens the interface, prints
// and decides the exit status.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hil/can/socketcan.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::replay {

struct BusRecording {
  std::string path;                // the run log read
  std::vector<can::Frame> frames;  // bus order; timestamp_us as recorded
  std::uint64_t batches = 0;       // hil/can_frames samples in the log
  std::uint64_t undecodable = 0;   // batches that do not deserialize (their frames are left out)
  std::uint64_t outside_window = 0;       // frames of batches outside [from_s, to_s]
  std::uint64_t frames_not_recorded = 0;  // frames the bridge could not record during the run
  logs::ReadStats read;                   // the reader's damage figures
};

// The frames of RUN (a run directory or a .hlog file) whose batches' simulated time lies in
// [from_s, to_s] (to_s < 0: to the end). False with `error` (naming the file) when the log
// cannot be opened or has no hil/can_frames topic of the CanFrameBatch type.
bool load_bus_recording(const std::string& run, double from_s, double to_s, BusRecording& rec, std::string& error);

struct BusReplayResult {
  std::uint64_t sent = 0, failed = 0;
  double wall_s = 0.0;  // from the first send to the last
  double span_s = 0.0;  // of the recorded stamps, first to last frame
};

// Sends `frames` in order on `bus`, frame k at (its stamp - the first's) / rate after the
// start on absolute deadlines (no drift); rate 0: as fast as the bus takes them. A full
// transmit queue is waited out briefly before a frame counts as failed.
BusReplayResult send_recorded_frames(can::SocketCan& bus, const std::vector<can::Frame>& frames, double rate);

}  // namespace hil::replay
