// Before a run: whether the airframe can fly at all, the run directory, and where HIL runs
// (the vcan sandbox when this kernel has no SocketCAN).
#pragma once

#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"

namespace hil::launch {

// Why the airframe cannot fly (not statically hoverable, with the analysis' reason), or "".
std::string cannot_hover(const config::AirframeFile& af, const std::string& given_as);

// Creates the run directory: `requested` (must be new or empty) or ROOT/<time>-<stem>[-k].
// Sets `run_dir` to its absolute path; returns an error message, empty on success.
std::string make_run_dir(const std::string& requested, const std::string& root, const std::string& stem, std::string& run_dir);

// Where the processes of a HIL run go on this machine.
enum class HilPlacement {
  kNative,        // this kernel has SocketCAN, or this process already runs in the sandbox
  kCanSegment,    // bridge and ESCs in the vcan sandbox, the rest on the host (can_segment.hpp)
  kWholeSandbox,  // every process in the sandbox: this user may not make network namespaces,
                  // or HIL_CAN_SEGMENT=off asks for it
};
HilPlacement hil_placement();

// HIL needs the whole command in the sandbox (hil_placement() is kWholeSandbox).
bool needs_vcan_sandbox();

// The vcan sandbox script (sandbox/run-in-vcan-sandbox; $HIL_HOME overrides the source tree).
std::string sandbox_script();

// Without SocketCAN on this kernel (and not already inside the sandbox): replaces this
// process by the same command line inside the user-mode-Linux vcan sandbox. Returns only
// when that is not needed (false) or failed (true, after printing why).
bool reexec_in_vcan_sandbox(const std::vector<std::string>& argv, const std::string& iface);
// The same inside the sandbox, as a child: returns its exit status (2 when it could not
// start), for a parent that goes on working meanwhile (the live view).
int run_in_vcan_sandbox(const std::vector<std::string>& argv, const std::string& iface);

// Real time over HIL where the kernel has no SocketCAN means the vcan sandbox, which runs at
// about half of real time: refused (the reason; empty when fine) unless `anyway`.
std::string realtime_hil_refusal(bool realtime, bool hil, bool anyway);

// Inside the sandbox one CPU runs every node with ~40 us syscalls: peers may be slower to
// answer (peer_timeout_s 10 s) and to start (ready_timeout_s 120 s: a real-time HIL start,
// six ESCs sending Status from the first moment, took 28 s of the default 30 here), and
// announce less often (discovery_announcement_s 1 s: each announcement goes to 32 ports,
// and at 250 ms ten participants took the sandbox's `hil bench can` from 0.091-0.099 x real
// time to 0.089).
// Applies inside the sandbox, and to a HIL run whose CAN segment runs there.
void allow_for_the_sandbox(config::RunConfig& rc);

}  // namespace hil::launch
