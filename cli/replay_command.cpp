#include "replay_command.hpp"

#include <signal.h>

#include <atomic>
#include <iostream>

#include "bus_replay_command.hpp"
#include "node_replay_command.hpp"
#include "rerun_command.hpp"

namespace hil::cli {

namespace {

std::atomic<bool> g_stop_playing{false};

// Ctrl-C (or a TERM) ends the play: the summary of what was played is still printed. The
// previous handlers come back when the play ends.
class StopOnSignals {
 public:
  StopOnSignals() {
    g_stop_playing = false;
    struct sigaction sa {};
    sa.sa_handler = [](int) { g_stop_playing = true; };
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace

void add_replay_command(CLI::App& app, replay::ReplayOptions& o, SecureRun& secure) {
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Replay a recorded run (docs/replay.md). RUN is a run directory or a .hlog file.\n"
      "  play (default)   republish every recorded sample on DDS with its recorded type, in\n"
      "                   simulated-time order, paced by simulated time x --rate, with a clock topic\n"
      "  --rerun          fly the run again from what the log holds (configuration, drill,\n"
      "                   airframe, seeds) in lockstep and compare the new log with the old one:\n"
      "                   `identical` (exit 0) or the first divergence (exit 1); with --set a what-if\n"
      "  --node NAME      feed one node (controller, plant) its recorded inputs, open loop, and\n"
      "                   compare its outputs with the recorded ones\n"
      "  --can            put the recorded CAN frames back on a bus at their recorded pace");
  cmd->add_option("run", o.run, "Run directory or .hlog file")->required();
  cmd->add_option("--rate", o.rate, "Play: simulated seconds per wall second (default 1; 0: as fast as the readers take them)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--from", o.from_s, "Play: start at this simulated time, s");
  cmd->add_option("--to", o.to_s, "Play: stop at this simulated time, s (default: the end)");
  cmd->add_option("--topics", o.topics, "Play: only these topics (comma-separated, e.g. hil/vehicle_state)")->delimiter(',');
  cmd->add_flag("--loop", o.loop, "Play: start again at the end until interrupted");
  cmd->add_option("--domain", o.domain, "Play: DDS domain id (default: derived from the process id)")->check(CLI::Range(0, 232));
  cmd->add_flag("--rerun", o.rerun, "Fly the run again in lockstep and compare record by record");
  cmd->add_option("--set", o.sets, "Rerun what-if: KEY=VALUE (repeatable): gains, failsafe policy, airframe fields, fault times");
  cmd->add_option("--node", o.node, "Replay one node against its recorded inputs")->check(CLI::IsMember({"controller", "plant"}));
  cmd->add_flag("--can", o.can, "Put the recorded CAN frames back on a bus");
  cmd->add_option("--iface", o.can_iface, "Bus replay: SocketCAN interface (default vcan0)");
  cmd->add_option("--run-dir", o.run_dir, "Where a rerun or node replay writes its own run (default runs/<time>-replay-...)");
  cmd->add_flag("--quiet", o.quiet, "No progress line");
  add_secure_options(cmd, secure);
}

int run_replay(replay::ReplayOptions o, const SecureRun& secure) {
  if (secure.on) {  // the player joins as identity "replay"; a rerun's nodes each as themselves
    if (const std::string why = secure.absolute_dir(o.security_dir); !why.empty()) {
      std::cerr << "hil replay: " << why << "\n";
      return 2;
    }
  }
  const int modes = int(o.rerun) + int(!o.node.empty()) + int(o.can);
  if (modes > 1) {
    std::cerr << "hil replay: --rerun, --node and --can are different modes: give one\n";
    return 2;
  }
  if (!o.sets.empty() && !o.rerun && o.node.empty()) {
    std::cerr << "hil replay: --set changes a --rerun or a --node replay\n";
    return 2;
  }
  if (o.rerun) return run_rerun(o, std::cout, std::cerr);
  if (!o.node.empty()) return run_node_replay(o, std::cout, std::cerr);
  if (o.can) return run_bus_replay(o, std::cout, std::cerr);
  const StopOnSignals signals;
  return replay::play(o, g_stop_playing, std::cout, std::cerr);
}

}  // namespace hil::cli
