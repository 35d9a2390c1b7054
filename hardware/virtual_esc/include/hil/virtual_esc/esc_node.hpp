// The hil-virtual-esc process: one VirtualEsc on a SocketCAN interface.
#pragma once

#include <atomic>
#include <iosfwd>

#include "hil/config/run_config.hpp"

namespace hil::can {

// Serves rotor `rotor_index` of the run's airframe as DroneCAN node esc_node_id_base + index
// until `stop`. Lockstep: time advances with the bridge's GlobalTimeSync; real time: with
// the monotonic clock. Returns 0, or 2 for a bad configuration or a missing interface.
int run_esc_node(const config::RunConfig& rc, int rotor_index, bool restarted, const std::atomic<bool>& stop, std::ostream& log);

}  // namespace hil::can
