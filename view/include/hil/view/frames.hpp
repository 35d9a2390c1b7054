// What the view shows, made from a run log: one frame per frame period of simulated time
// (the newest sample of every topic before it) and the log's events, each kept as the JSON
// text the page reads (docs/view.md). Pure: records in, frames out, no I/O.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ControllerStatus.h"
#include "EscTelemetry.h"
#include "RotorCommand.h"
#include "VehicleState.h"

namespace hil::view {

// "disarmed", "nominal" or "failsafe", as the page and /api/status name the modes.
const char* mode_name(msg::ControllerMode m);

// One frame of the page (docs/view.md, /api/frames), as a JSON object's text.
// `command`, `telemetry`, `status` are the newest before the state (nullptr: none yet);
// `can_bus_load` is the worst-case share of a 1 Mbit/s bus since the previous frame (NaN: no bus).
std::string frame_json(std::uint64_t seq, const msg::VehicleState& state, const Eigen::Vector3d& p_ref_W_m,
                       const msg::RotorCommand* command, const msg::EscTelemetry* telemetry,
                       const msg::ControllerStatus* status, double can_bus_load);

// A bounded, append-only list of JSON texts with sequence numbers: the oldest are evicted
// (and counted) beyond `capacity`.
class JsonRing {
 public:
  explicit JsonRing(std::size_t capacity) : capacity_(capacity) {}
  void push(std::string json);
  std::uint64_t next() const { return first_ + items_.size(); }  // sequence number of the next push
  std::uint64_t evicted() const { return first_; }  // also the sequence number of the oldest held
  // `{"next": N, "first_held": F, "<key>": [items with seq >= since, at most max]}`.
  std::string page(const char* key, std::uint64_t since, std::size_t max) const;

 private:
  std::size_t capacity_;
  std::uint64_t first_ = 0;
  std::deque<std::string> items_;
};

// Frame period for a run of `duration_s`: 20 ms, longer when the run would make more than
// `max_frames` frames.
double frame_period_s(double duration_s, std::size_t max_frames);

}  // namespace hil::view
