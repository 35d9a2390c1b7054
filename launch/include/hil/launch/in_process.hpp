// The in-process lane of a lockstep SIL run (`--in-process` of hil fly, drill, campaign):
// the real plant, controller and ground-station recorder nodes in this process, on one
// MemoryBus and the simulated clock of node::InProcessRun, writing the run directory a
// session of processes writes (run.hlog, the node logs and stats; the caller then writes the
// summary and reports as for the DDS lane). The DDS lane (run_session) stays the reference:
// the two logs hold the same samples (tests/test_in_process.cpp, compared as
// `hil replay --rerun` compares).
#pragma once

#include <string>

#include "hil/config/run_config.hpp"
#include "hil/launch/session.hpp"

namespace hil::launch {

// Why this run cannot be flown in process (it needs processes, a CAN bus or a wall clock),
// naming the fault or the option and saying to drop --in-process; "" when it can.
std::string in_process_refusal(const config::RunConfig& rc);

// Flies rc (its run directory and config.yaml must exist) in process. The result as
// run_session's: "completed", or the node that failed and how; wall_s and its split.
SessionResult run_in_process(const config::RunConfig& rc, bool quiet);

}  // namespace hil::launch
