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
  // Where wall_s went (the in-process lane measures it): building the nodes (loading the
  // airframe, its analysis, opening the log) and stepping them to the end.
  double startup_s = 0.0, flight_s = 0.0;
  bool in_process = false;
  std::vector<ExecutedFault> executed;
};

// Set by SIGINT/SIGTERM handlers that run_session installs.
extern std::atomic<bool> g_interrupted;

// Where a node of a lockstep run runs, so that the loop's turns come quickly:
// - SIL: the plant and the controller take turns, each on a CPU of its own (the first two
//   of `cpus`) with the DDS threads it starts: a sample's hand-over from a participant's
//   receive thread to its node thread stays on one CPU, and neither is moved between CPUs;
// - the ground station at nice 10: it records in the loop's idle moments instead of
//   preempting it (its readers keep every sample until it takes them);
// - every node SCHED_BATCH: a thread woken does not preempt the running one. A DDS receive
//   thread signals the node thread while it still holds the reader's lock; woken at once, the
//   node thread would find the lock taken and block again (two context switches more per
//   sample). Real time keeps wake-up preemption: there a woken node has a deadline.
// Real time, fewer than 2 CPUs (no pinning) and HIL_LOCKSTEP_SCHEDULING=off leave every node
// to the scheduler; another value of that variable throws, naming it.
struct Placement {
  int cpu = -1;  // -1: any
  int nice = 0;
  bool batch = false;
};
Placement lockstep_placement(const config::RunConfig& rc, const std::string& name, const std::vector<int>& cpus);

// A controller of the user's own (rc.controller_command; docs/controller.md): its command
// line, placeholders filled in, and the variables the launcher adds to its environment:
// HIL_RUN_CONFIG, HIL_RUN_DIR, HIL_DDS_DOMAIN, HIL_NODE_NAME (controller), HIL_WIRING,
// HIL_TIME_MODE, HIL_RECORDER (1: a ground station records the run), with --secure
// HIL_SECURITY_DIR and HIL_SECURITY_IDENTITY, for a restart HIL_DDS_PARTICIPANT_ID
// (`participant_id` >= 0), and FASTRTPS_DEFAULT_PROFILES_FILE (the shipped loopback profile)
// unless `env` or this process' environment sets it already. `env` (e.g. the CAN segment's
// host side) is kept.
struct ForeignCommand {
  std::vector<std::string> argv;
  std::vector<std::string> env;
};
ForeignCommand foreign_controller(const config::RunConfig& rc, std::vector<std::string> env, int participant_id);

// The run directory and its config.yaml must exist. `n_rotors` sizes the HIL wiring.
SessionResult run_session(const config::RunConfig& rc, int n_rotors, bool quiet);

}  // namespace hil::launch
