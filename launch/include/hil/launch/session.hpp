// One run of the product's processes (plant, controller, ground station; in HIL also the CAN
// bridge and one virtual ESC per rotor), supervised until the plant is done, a node fails or
// the user interrupts. Drill process faults (kill/restart, freeze) and the babbling node are
// carried out here, timed by the plant's simulation clock. Shared by `hil fly` and `hil drill`.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"

namespace hil::cli {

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

// Why the airframe cannot fly (not statically hoverable, with the analysis' reason), or "".
std::string cannot_hover(const config::AirframeFile& af, const std::string& given_as);

// Creates the run directory: `requested` (must be new or empty) or ROOT/<time>-<stem>[-k].
// Sets `run_dir` to its absolute path; returns an error message, empty on success.
std::string make_run_dir(const std::string& requested, const std::string& root, const std::string& stem, std::string& run_dir);

// A DDS domain id no other run on this machine is using, by any user: claimed with a lock
// file in /tmp/hil-dds-domains (mode 1777, lock files 0666; $HIL_DOMAIN_LOCK_DIR overrides)
// held until the returned fd is closed, and with no Fast DDS port of that domain left in
// /dev/shm (stale ones are removed). -1 when none is free, with the reason (paths, errors).
int claim_domain(std::uint32_t& domain, std::string& error);

// Removes the Fast DDS shared-memory files in /dev/shm that processes killed without closing
// (SIGKILL) left behind, as `fastdds shm clean` does: segments whose lock nobody holds, and
// ports of domains no hil run has claimed; and data-sharing pools no process maps. Files of
// other users stay (sticky /dev/shm), and so do files younger than 5 s (being set up).
// Returns the number of files removed.
int clean_stale_shm();

}  // namespace hil::cli
