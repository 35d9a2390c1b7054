// Lockstep: the controller answers the state measurement of time t > 0 with the ESC
// telemetry of t (SIL: the plant's of the tick; HIL: the bridge's of the tick ending at t),
// so that a run is the same run whatever the processes' timing. A source that does not
// deliver it is waited for once (a quarter of the peer timeout); then the controller raises
// telemetry_silent and waits no more until the source is heard again. Stated once: the
// controller node follows it live, node replay over a recorded log.
#pragma once

#include <cstdint>

namespace hil::controller {

class TelemetryRule {
 public:
  // Does the answer to the measurement of `t_ns` wait for telemetry, the newest heard being
  // of `telemetry_ns`?
  bool must_wait(std::uint64_t t_ns, std::uint64_t telemetry_ns) {
    if (!live_ && telemetry_ns >= t_ns) live_ = true;  // heard again
    return live_ && t_ns > 0 && telemetry_ns < t_ns;
  }
  // The wait ended without it: the source is silent.
  void silent() { live_ = false; }

 private:
  bool live_ = true;
};

}  // namespace hil::controller
