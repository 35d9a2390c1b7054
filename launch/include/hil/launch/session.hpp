// One run of the product's processes (plant, controller, ground station; in HIL also the CAN
// bridge and one virtual ESC per rotor), supervised until the plant is done, a node fails or
// the user interrupts. The drill's process faults and the babbling node (FaultScheduler) are
// carried out here, timed by the plant's simulation clock. Shared by `hil fly` and `hil drill`.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::launch {

struct ExecutedFault {
  double sim_s = 0.0;  // the plant's simulation time when it was carried out
  std::string what;    // e.g. "process_kill controller", "restart controller"
};

struct SessionResult {
  std::string exit_reason = "completed";  // or "interrupted", "<node> killed by signal 9 ...", ...
  double wall_s = 0.0;
  std::vector<ExecutedFault> executed;
};

// Set by SIGINT/SIGTERM handlers that run_session installs.
extern std::atomic<bool> g_interrupted;

// The run directory and its config.yaml must exist. `n_rotors` sizes the HIL wiring.
SessionResult run_session(const config::RunConfig& rc, int n_rotors, bool quiet);

}  // namespace hil::launch
