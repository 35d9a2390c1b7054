#include "replay_command.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <iostream>

#include "bus_replay_command.hpp"
#include "hil/launch/domain.hpp"
#include "hil/logs/summary.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/run_source.hpp"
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

// The play's summary: per topic, what was published and why anything was not; the exit
// status (3 when a sample was not published or not acknowledged).
int print_play_summary(const replay::ReplayOptions& o, std::uint32_t domain, const replay::PlayResult& p, std::ostream& out) {
  std::uint64_t published = 0, failed = 0;
  for (const replay::PlayedTopicCounts& t : p.topics) {
    published += t.published;
    failed += t.failed;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.3f", p.play_s);
  out << "hil replay: played " << p.path << " on DDS domain " << domain << ": " << published << " samples in " << buf << " s";
  if (p.play_s > 0) out << " (" << static_cast<long long>(static_cast<double>(published) / p.play_s) << " samples/s)";
  out << ", sim " << logs::seconds_text(p.begin_ns) << " .. " << logs::seconds_text(p.end_ns) << " s, rate "
      << replay::rate_text(o.rate);
  if (p.passes > 1) out << ", " << p.passes << " passes";
  out << (p.interrupted ? ", interrupted" : "") << "\n";
  std::snprintf(buf, sizeof buf, "  %-26s %-30s %8s %10s %10s %8s\n", "topic", "type", "readers", "recorded", "published",
                "failed");
  out << buf;
  for (const replay::PlayedTopicCounts& t : p.topics) {
    std::snprintf(buf, sizeof buf, "  %-26s %-30s %8s %10llu %10llu %8llu\n", t.name.c_str(), t.type.c_str(),
                  t.played ? std::to_string(t.readers).c_str() : "-", static_cast<unsigned long long>(t.recorded),
                  static_cast<unsigned long long>(t.published), static_cast<unsigned long long>(t.failed));
    out << buf;
  }
  out << "  skipped: " << p.filtered << " not in --topics, " << p.outside_window << " outside --from/--to";
  if (p.no_schema > 0) out << ", " << p.no_schema << " of a topic whose SCHEMA record was lost";
  if (p.type_conflict > 0) out << ", " << p.type_conflict << " of a topic recorded again with another type";
  out << "\n";
  replay::print_log_damage(p.read, out);
  int status = 0;
  if (failed > 0) {
    out << "  " << failed << " sample(s) could not be published (a reader too slow for --rate; --rate 0 waits for it)\n";
    status = 3;
  }
  if (!p.unacknowledged.empty()) {
    out << "  not acknowledged by every reader within " << p.ack_timeout.count() << " s:";
    for (const std::string& n : p.unacknowledged) out << " " << n;
    out << "\n";
    status = 3;
  }
  return status;
}

// Play: the window checked, a DDS domain of its own (unless --domain), the play, the summary.
int run_play(const replay::ReplayOptions& o) {
  if (o.to_s >= 0 && o.to_s < o.from_s) {
    std::cerr << "hil replay: --to " << o.to_s << " is before --from " << o.from_s << "\n";
    return 2;
  }
  std::uint32_t domain = 0;
  int domain_lock = -1;
  if (o.domain >= 0) {
    domain = static_cast<std::uint32_t>(o.domain);
  } else if (std::string why; (domain_lock = launch::claim_domain(domain, why)) < 0) {
    std::cerr << "hil replay: " << why << "\n";
    return 3;
  }
  const StopOnSignals signals;
  replay::PlayResult result;
  int status = replay::play(o, domain, g_stop_playing, result, std::cerr);
  if (status == 0) status = print_play_summary(o, domain, result, std::cout);
  if (domain_lock >= 0) close(domain_lock);
  return status;
}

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
  return run_play(o);
}

}  // namespace hil::cli
