// Node replay (`hil replay RUN --node controller|plant`, docs/replay.md): one node fed its
// recorded inputs, open loop, in-process (MemoryBus ports, a simulated clock), and its
// outputs compared sample by sample (matched by seq) with the recorded ones. The command
// (cli/node_replay_command.hpp) calls replay_node_log and writes the reports below.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::replay {

// One output topic compared with the log. A sample is identical when its serialized bytes
// (CDR, as the log stores them) are; the channels are the numbers the report shows the
// difference of (rotor commands: one channel per rotor, |delta omega| in rad/s).
struct StreamDiff {
  std::string topic;  // e.g. "hil/rotor_command"
  std::string unit;   // of the channels' differences, e.g. "rad/s"
  std::vector<std::string> channels;
  std::uint64_t recorded = 0;   // samples of the topic in the log (in the compared window)
  std::uint64_t replayed = 0;   // samples the replayed node wrote (in the compared window)
  std::uint64_t compared = 0;   // matched by seq
  std::uint64_t identical = 0;  // byte for byte
  std::uint64_t missing = 0;    // recorded, but the replay wrote no sample of that seq
  std::uint64_t extra = 0;      // written by the replay, not in the log
  std::vector<double> max_abs;  // per channel, over the compared samples

  // The first compared sample that is not identical (seq order).
  bool has_first = false;
  std::uint32_t first_seq = 0;
  std::int64_t first_t_ns = 0;
  int first_channel = -1;  // -1: the channels agree, another field differs (`first_field`)
  double first_recorded = 0.0, first_replayed = 0.0;
  std::string first_field;  // e.g. "controller_mode", when first_channel < 0

  // Every compared sample in seq order: its simulated time and |difference| per channel (the plot).
  std::vector<double> t_s;
  std::vector<std::vector<double>> abs_diff;  // [channel][sample]
  // The largest |difference| per channel in each second of simulated time: [bin][channel].
  double bin_s = 1.0;
  std::vector<std::vector<double>> bin_max;

  bool diverged() const { return identical != compared || missing != 0 || extra != 0; }
};

struct NodeReplayResult {
  std::string node;  // "controller" or "plant"
  std::string run_log;
  config::Wiring wiring = config::Wiring::kSil;
  config::TimeMode time_mode = config::TimeMode::kLockstep;
  std::vector<config::Fault> faults;  // the run's fault schedule (marked on the plots)
  std::vector<StreamDiff> streams;    // streams[0] is the headline: rotor commands / vehicle state
  // What the replay could not reproduce and why (a restart, a gap in the log, real time).
  std::vector<std::string> notes;
  // When the log cannot be reproduced after some simulated time (the controller restarted in a
  // drill), the comparison stops there; < 0: the whole run is compared.
  double compared_until_s = -1.0;
  // Whether a bit-for-bit comparison is meaningful at all (false in real time: the inputs a
  // node saw depend on when they arrived, which the log does not hold exactly).
  bool reproducible = true;
  std::uint64_t inputs_fed = 0;  // recorded input samples written to the node
  double wall_s = 0.0;

  bool diverged() const;
};

// Replays `node` ("controller" or "plant") of the run whose log is `log_path`, under `rc`
// (the run's configuration, possibly changed). `node_log` takes the node's own log lines.
// False with `error` (file and reason) when the log or the configuration cannot be replayed
// (e.g. the HIL plant, whose rotor speeds come over the motor wiring, not the log).
bool replay_node_log(const std::string& node, const config::RunConfig& rc, const std::string& log_path, std::ostream& node_log,
                     NodeReplayResult& out, std::string& error);

// The report as text (the table the CLI prints) and as JSON (RUN_OUT/node_replay.json).
void print_node_replay(const NodeReplayResult& r, std::ostream& out);
std::string node_replay_json(const NodeReplayResult& r);
// A self-contained page (postrun/html.hpp) with |difference| over time per channel.
std::string node_replay_html(const NodeReplayResult& r);

}  // namespace hil::replay
