// `hil replay RUN`: a recorded run played back (docs/replay.md). Four modes, a library API
// each; the commands in cli/ parse the options into ReplayOptions, print and exit:
//   play    republish every recorded sample on DDS, paced by simulated time (play() below)
//   rerun   fly the run again from what its log holds, in lockstep, and compare
//           (rerun.hpp; the command: cli/rerun_command)
//   node    feed one node its recorded inputs, open loop, and compare its outputs
//           (node_replay.hpp; the command: cli/node_replay_command)
//   can     put the recorded CAN frames back on a bus at their recorded pace
//           (bus_replay.hpp; the command: cli/bus_replay_command)
// The commands' exit status: 0 done (rerun: identical), 1 a divergence, 2 bad input (named
// in the message), 3 the run or the bus failed.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace hil::replay {

struct ReplayOptions {
  std::string run;  // a run directory or a .hlog file
  // play
  double rate = 1.0;     // simulated seconds per wall second; 0: as fast as the readers take them
  double from_s = 0.0;   // simulated time window
  double to_s = -1.0;    // < 0: to the end
  std::vector<std::string> topics;  // empty: every recorded topic
  bool loop = false;
  int domain = -1;  // -1: derived from the process id
  // rerun
  bool rerun = false;
  std::vector<std::string> sets;  // KEY=VALUE what-if changes
  // node replay
  std::string node;  // "controller" or "plant"
  // bus replay
  bool can = false;
  std::string can_iface = "vcan0";
  std::string run_dir;  // where a rerun or a node replay writes its own run; empty: beside the runs
  std::string runs_root = "runs";
  bool quiet = false;
  // --secure: DDS Security with this directory's files (play: as identity "replay"; rerun:
  // every node of the new run); empty: none.
  std::string security_dir;
  std::vector<std::string> argv;  // the command line, to re-run inside the vcan sandbox
};

// Plays until the end (with --loop: again and again) or until `stop` is raised; the caller
// owns the signals (the CLI raises it on SIGINT/SIGTERM). Returns the exit status.
int play(const ReplayOptions& o, const std::atomic<bool>& stop, std::ostream& out, std::ostream& err);

}  // namespace hil::replay
