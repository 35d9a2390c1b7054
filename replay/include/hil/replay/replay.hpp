// `hil replay RUN`: a recorded run played back (docs/replay.md). Four modes, a library API
// each; the commands in cli/ parse the options into ReplayOptions, print and exit:
//   play    republish every recorded sample on DDS, paced by simulated time (play() below;
//           the command: cli/replay_command)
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
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "hil/logs/run_log_reader.hpp"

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

// One recorded topic, as played.
struct PlayedTopicCounts {
  std::string name, type;
  bool played = false;  // selected (--topics): it had a writer
  int readers = 0;      // matched at the end
  std::uint64_t recorded = 0, published = 0, failed = 0;
};

// What a play did; the command prints it and decides the exit status.
struct PlayResult {
  std::string path;  // the log played
  std::vector<PlayedTopicCounts> topics;
  std::uint64_t filtered = 0, outside_window = 0;  // not played: not in --topics, outside --from/--to
  std::uint64_t no_schema = 0;                     // DATA of a topic id without a SCHEMA (lost to damage)
  std::uint64_t type_conflict = 0;                 // DATA of a topic name recorded again with another type
  logs::ReadStats read;
  std::int64_t begin_ns = 0, end_ns = 0, sim_ns = 0;  // the window played, the last time reached
  int passes = 0;
  double play_s = 0.0;  // until every reader acknowledged
  std::chrono::seconds ack_timeout{5};
  std::vector<std::string> unacknowledged;
  bool interrupted = false;  // the caller's stop flag was raised
};

// Plays o.run on DDS domain `domain` until the end (with --loop: again and again) or until
// `stop` is raised; the caller owns the signals and the domain. The progress line and the
// readers found go to `err`. Returns 0 played (`result`), 2 the log cannot be played, 3 DDS
// failed (both said on `err`).
int play(const ReplayOptions& o, std::uint32_t domain, const std::atomic<bool>& stop, PlayResult& result, std::ostream& err);

// "0 (as fast as the readers take them)", or the rate as %g.
std::string rate_text(double rate);

}  // namespace hil::replay
