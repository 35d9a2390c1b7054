#include "hil/launch/session.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "hil/launch/can_segment.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/fault_scheduler.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/launch/process.hpp"
#include "hil/config/controller_command.hpp"
#include "hil/config/run_nodes.hpp"
#include "hil/dds/dds.hpp"
#include "hil/node/progress.hpp"
#include "hil/node/wiring.hpp"

namespace hil::launch {

std::atomic<bool> g_interrupted{false};

namespace {

using Clock = std::chrono::steady_clock;

// Follows the plant's progress reports (node/progress.hpp): the simulated time (which times
// the drill's process faults) and the line on the terminal.
class Progress {
 public:
  Progress(bool quiet, int fd, double duration_s) : quiet_(quiet), tty_(isatty(STDERR_FILENO)), reader_(fd), duration_s_(duration_s) {}
  void pump() {
    const std::optional<node::ProgressReport>& r = reader_.poll();
    if (!r) return;
    sim_s_ = 1e-9 * static_cast<double>(r->sim_ns);
    const double wall_s = 1e-9 * static_cast<double>(r->wall_ns);
    const auto now = Clock::now();
    if (quiet_ || now - last_ < std::chrono::milliseconds(tty_ ? 200 : 5000)) return;
    last_ = now;
    char buf[160];
    std::snprintf(buf, sizeof buf, "  sim %6.2f / %.2f s  wall %6.2f s  real-time factor %5.2f", sim_s_, duration_s_, wall_s,
                  wall_s > 0 ? sim_s_ / wall_s : 0.0);
    std::cerr << (tty_ ? "\r" : "") << buf << (tty_ ? "" : "\n") << std::flush;
    shown_ = true;
  }
  void finish() {
    if (tty_ && shown_) std::cerr << "\n";
  }
  double sim_s() const { return sim_s_; }

 private:
  bool quiet_, tty_, shown_ = false;
  node::ProgressReader reader_;
  const double duration_s_;
  Clock::time_point last_{};
  double sim_s_ = 0.0;
};

// HIL: one process for every ESC ("escs", EscGroupNode), unless a drill's process fault
// kills, freezes or restarts one of them, which then needs its own process (escN, 1-based).
bool one_process_per_esc(const config::RunConfig& rc) {
  return std::any_of(rc.faults.begin(), rc.faults.end(), [](const config::Fault& f) { return f.node.rfind("esc", 0) == 0; });
}

// The last "not ready within" line of a node's log, or "".
std::string not_ready_line(const std::string& log_path) {
  std::ifstream in(log_path);
  std::string found;
  for (std::string l; std::getline(in, l);) {
    if (l.find(": not ready within") != std::string::npos) found = l;
  }
  return found;
}

}  // namespace

ForeignCommand foreign_controller(const config::RunConfig& rc, std::vector<std::string> env, int participant_id) {
  const std::string run_config = rc.run_dir + "/config.yaml";
  ForeignCommand c;
  c.argv = config::expand_placeholders(config::split_command(rc.controller_command, "controller_command"), run_config, rc.run_dir,
                                       rc.domain_id);
  const bool has_profile =
      std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") != nullptr ||
      std::any_of(env.begin(), env.end(), [](const std::string& e) { return e.rfind("FASTRTPS_DEFAULT_PROFILES_FILE=", 0) == 0; });
  if (!has_profile) env.push_back("FASTRTPS_DEFAULT_PROFILES_FILE=" + dds::shipped_profile_path());
  env.insert(env.end(), {"HIL_RUN_CONFIG=" + run_config, "HIL_RUN_DIR=" + rc.run_dir, "HIL_DDS_DOMAIN=" + std::to_string(rc.domain_id),
                         "HIL_NODE_NAME=controller", std::string("HIL_WIRING=") + config::to_string(rc.wiring),
                         std::string("HIL_TIME_MODE=") + config::to_string(rc.time_mode),
                         std::string("HIL_RECORDER=") + (rc.ground_station ? "1" : "0")});
  if (!rc.security_dir.empty()) {
    env.push_back("HIL_SECURITY_DIR=" + rc.security_dir);
    env.push_back("HIL_SECURITY_IDENTITY=" + node::security_identity(node::NodeName::kController, rc.wiring));
  }
  if (participant_id >= 0) env.push_back("HIL_DDS_PARTICIPANT_ID=" + std::to_string(participant_id));
  c.env = std::move(env);
  return c;
}

// Measured on 2 cores, SIL hover with the recorder: real-time factor ~13 unpinned, ~15 with
// the plant and the controller pinned, ~18 with the recorder at nice 10 too, ~21 with every
// node SCHED_BATCH as well; HIL with the CAN segment in the sandbox: 0.55 -> 0.88 by SCHED_BATCH.
Placement lockstep_placement(const config::RunConfig& rc, const std::string& name, const std::vector<int>& cpus) {
  const char* env = std::getenv("HIL_LOCKSTEP_SCHEDULING");
  const std::string setting = env == nullptr ? "on" : env;
  if (setting != "on" && setting != "off")
    throw std::runtime_error("HIL_LOCKSTEP_SCHEDULING='" + setting + "': expected on or off");
  if (rc.time_mode != config::TimeMode::kLockstep || setting == "off") return {};
  const bool pin = rc.wiring == config::Wiring::kSil && cpus.size() >= 2;
  if (name == "plant" && pin) return {cpus[0], 0, true};
  if (name == "controller" && pin) return {cpus[1], 0, true};
  if (name == "ground_station") return {-1, 10, true};
  return {-1, 0, true};
}

namespace {

bool is_remote(const config::RunConfig& rc, const std::string& name) {
  return std::find(rc.remote_nodes.begin(), rc.remote_nodes.end(), name) != rc.remote_nodes.end();
}

// Every node but the plant (and those started by hand, rc.remote_nodes), in start order: the
// ground station first (it records from the start), in HIL the ESCs and the bridge, the
// controller last.
std::vector<std::string> node_names(const config::RunConfig& rc, int n_rotors) {
  std::vector<std::string> names;
  if (rc.ground_station) names.push_back("ground_station");
  if (rc.wiring == config::Wiring::kHil) {
    const auto foreign = [&](int i) { return std::find(rc.foreign_escs.begin(), rc.foreign_escs.end(), i) != rc.foreign_escs.end(); };
    if (one_process_per_esc(rc)) {
      for (int i = 0; i < n_rotors; ++i) {
        if (!foreign(i)) names.push_back("esc" + std::to_string(i + 1));
      }
    } else if (static_cast<int>(rc.foreign_escs.size()) < n_rotors) {  // the user's own ESCs are not started
      names.push_back("escs");
    }
    names.push_back("can_bridge");
  }
  names.push_back("controller");
  std::erase_if(names, [&](const std::string& n) { return is_remote(rc, n); });
  return names;
}

// The processes of one run: started, supervised, faulted on schedule and stopped.
class Session {
 public:
  Session(const config::RunConfig& rc, int n_rotors, bool quiet)
      : rc_(rc),
        quiet_(quiet),
        bin_(executable_dir()),
        args_{"--run-config", rc.run_dir + "/config.yaml"},
        names_(node_names(rc, n_rotors)),
        faults_(rc.faults, {names_.begin(), names_.end()}, rc.wiring == config::Wiring::kHil ? rc.can_iface : "") {}

  SessionResult run() {
    const auto t0 = Clock::now();
    if (const std::string e = start_all(); !e.empty()) {
      result_.exit_reason = "cannot start the nodes: " + e;
      return result_;
    }
    progress_.emplace(quiet_, plant_.progress_fd, rc_.duration_s);
    supervise(t0);
    shut_down();
    explain_not_ready();
    result_.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return result_;
  }

 private:
  // Starts (or restarts) one node by name; throws when it cannot. A restarted DDS node takes
  // a participant id of its own (16 and up), never the killed one's (dds::Participant).
  void start(const std::string& name, bool restart) {
    std::vector<std::string> dds_args = args_;
    const int participant_id = restart ? 16 + restarts_++ % 16 : -1;
    if (restart) dds_args.insert(dds_args.end(), {"--participant-id", std::to_string(participant_id)});
    const config::RunNode& node = *config::run_node(name);
    if (name == "controller" && foreign()) {
      SpawnOptions o = on_host(name);
      ForeignCommand c = foreign_controller(rc_, o.env, participant_id);
      o.env = std::move(c.env);
      const std::vector<std::string> args(c.argv.begin() + 1, c.argv.end());
      nodes_[name] = spawn(name, c.argv.front(), args, rc_.run_dir + "/controller.log", false, o);
    } else if (node.dds) {
      nodes_[name] = spawn_node(node, name, dds_args);
    } else if (const int rotor = config::esc_rotor(name); rotor > 0) {  // escN, 1-based
      std::vector<std::string> a = args_;
      a.insert(a.end(), {"--rotor", std::to_string(rotor - 1)});
      if (restart) a.push_back("--restarted");
      nodes_[name] = spawn_node(node, name, a);
    } else {  // escs
      std::vector<std::string> a = args_;
      a.push_back("--all-rotors");
      nodes_[name] = spawn_node(node, name, a);
    }
  }

  bool foreign() const { return !rc_.controller_command.empty(); }
  // A node as messages name it: the user's controller with its command.
  std::string who(const std::string& name) const {
    return name == "controller" && foreign() ? "controller '" + rc_.controller_command + "'" : name;
  }
  std::string describe(const std::string& name, const Child& c) const {
    const bool not_started = name == "controller" && foreign() && c.signal == 0 && c.exit_status == 127;
    return who(name) + " " + c.describe() + (not_started ? " (it could not be started: see " + rc_.run_dir + "/controller.log)" : "");
  }
  // A run that never started because a node was not ready: the plant's and the ground
  // station's words for it; when they name the user's controller, the run's reason is it.
  void explain_not_ready() {
    if (result_.exit_reason == "completed" || result_.exit_reason == "interrupted" || !progress_) return;
    const std::string plant = not_ready_line(rc_.run_dir + "/plant.log"), gs = not_ready_line(rc_.run_dir + "/ground_station.log");
    if (foreign() && (plant.find("controller") != std::string::npos || gs.find("(controller") != std::string::npos)) {
      result_.exit_reason = "the " + who("controller") + " never became ready within " + std::to_string(std::lround(rc_.ready_timeout_s)) +
                            " s (it must match every topic of docs/controller.md and then publish NODE_READY on hil/node_state)";
      for (const std::string& l : {plant, gs}) {
        if (!l.empty()) result_.exit_reason += "; " + l;
      }
    } else if (!plant.empty() && result_.exit_reason.rfind("plant ", 0) == 0) {
      result_.exit_reason += ": " + plant;
    }
  }

  // The CAN segment's nodes run in the sandbox when it is split off, the rest here.
  Child spawn_node(const config::RunNode& node, const std::string& name, const std::vector<std::string>& args) {
    const std::string log = rc_.run_dir + "/" + name + ".log", exe = bin_ + "/" + node.executable;
    if (segment_ && node.on_can_bus) return segment_->spawn(name, exe, args, log, lockstep_placement(rc_, name, cpus_).batch);
    return spawn(name, exe, args, log, false, on_host(name));
  }
  SpawnOptions on_host(const std::string& name) const {
    SpawnOptions o = segment_ ? segment_->host_side() : SpawnOptions{};
    const Placement p = lockstep_placement(rc_, name, cpus_);
    o.cpu = p.cpu;
    o.nice = p.nice;
    o.batch = p.batch;
    return o;
  }
  void signal_node(Child& c, int sig) {
    if (c.in_sandbox) {
      segment_->signal(c, sig);
    } else if (c.running) {
      kill(c.pid, sig);
    }
  }
  bool poll_node(Child& c) { return c.in_sandbox ? segment_->poll(c) : poll(c); }
  void stop_node(Child& c, std::chrono::milliseconds grace) { c.in_sandbox ? segment_->stop(c, grace) : stop(c, grace); }

  // Every node, the plant last (its clock starts the run); on failure stops those started.
  std::string start_all() {
    try {
      if (rc_.wiring == config::Wiring::kHil && hil_placement() == HilPlacement::kCanSegment) {
        if (!quiet_) std::cerr << "  CAN segment (bridge, ESCs) in the user-mode-Linux vcan sandbox, the rest on this host\n";
        segment_.emplace(rc_.run_dir, rc_.can_iface, std::chrono::seconds(static_cast<long>(rc_.ready_timeout_s)));
      }
      for (const std::string& name : names_) start(name, false);
      for (const std::string& name : rc_.remote_nodes) {
        std::cerr << "  waiting up to " << rc_.ready_timeout_s << " s for " << name << ", started by hand: hil node " << name
                  << " --config " << rc_.run_dir << "/config.yaml [--profile XML]\n";
      }
      std::vector<std::string> plant_args = args_;
      plant_args.insert(plant_args.end(), {"--progress-fd", std::to_string(kChildProgressFd)});
      plant_ = spawn("plant", bin_ + "/hil-plant", plant_args, rc_.run_dir + "/plant.log", true, on_host("plant"));
    } catch (const std::exception& e) {
      for (auto& [name, c] : nodes_) stop_node(c, std::chrono::milliseconds(2000));
      return e.what();
    }
    return "";
  }

  // Runs until the plant is done, a node fails, or the user interrupts.
  void supervise(Clock::time_point t0) {
    while (true) {
      progress_->pump();
      poll(plant_);
      for (auto& [name, c] : nodes_) poll_node(c);
      if (g_interrupted) {
        result_.exit_reason = "interrupted";
        return;
      }
      const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
      for (const ProcessAction& a : faults_.due(progress_->sim_s(), wall_s)) carry_out(a);
      if (!plant_.running) {
        if (plant_.signal != 0 || plant_.exit_status != 0) result_.exit_reason = "plant " + plant_.describe();
        return;
      }
      if (const std::string failed = failed_node(); !failed.empty()) {
        result_.exit_reason = failed;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  void carry_out(const ProcessAction& a) {
    switch (a.kind) {
      case ActionKind::kKill: signal_node(nodes_[a.node], SIGKILL); break;
      case ActionKind::kFreeze: signal_node(nodes_[a.node], SIGSTOP); break;
      case ActionKind::kResume: signal_node(nodes_[a.node], SIGCONT); break;
      case ActionKind::kRestart:
        poll_node(nodes_[a.node]);
        try {
          start(a.node, true);
        } catch (const std::exception& e) {
          note(a.note + " failed: " + e.what());
          return;
        }
        break;
      case ActionKind::kBabbleStart:
        // A foreign node floods the bus with random extended frames (can-utils' cangen).
        babbler_ = babbler();
        break;
      case ActionKind::kBabbleStop: stop_node(babbler_, std::chrono::milliseconds(500)); break;
    }
    note(a.note);
  }

  Child babbler() {
    const std::vector<std::string> args = {rc_.can_iface, "-e", "-g", "0", "-I", "r", "-L", "8", "-D", "r"};
    const std::string log = rc_.run_dir + "/babbler.log";
    return segment_ ? segment_->spawn("babbler", "/usr/bin/cangen", args, log, false)
                    : spawn("babbler", "/usr/bin/cangen", args, log, false);
  }

  void note(const std::string& what) {
    result_.executed.push_back({progress_->sim_s(), what});
    if (!quiet_) std::cerr << (isatty(STDERR_FILENO) ? "\r" : "") << "  t = " << progress_->sim_s() << " s: " << what << "\n";
  }

  // "<node> <how it ended>" for a node that ended when it must not have, else "".
  std::string failed_node() const {
    for (const auto& [name, c] : nodes_) {
      if (c.running || faults_.down(name)) continue;
      // Only the nodes that end with the plant may end on their own.
      if (config::run_node(name)->ends_with_plant && c.signal == 0 && c.exit_status == 0) continue;
      return describe(name, c);
    }
    return "";
  }

  // Stop order: plant and controller first (they wait for the recorder to acknowledge),
  // the ground station last so that it records everything they sent.
  void shut_down() {
    for (const std::string& name : faults_.still_frozen()) signal_node(nodes_[name], SIGCONT);
    stop_node(babbler_, std::chrono::milliseconds(500));
    // At least two peer timeouts: in the sandbox (peer timeout 10 s) a real-time HIL bridge
    // still publishing its recorded frames needed more than the native 3 s.
    const auto grace = std::max(std::chrono::milliseconds(result_.exit_reason == "completed" ? 8000 : 3000),
                                std::chrono::milliseconds(static_cast<long>(2000 * rc_.peer_timeout_s)));
    std::vector<Child*> order = {&plant_};
    for (const config::RunNode& n : config::kRunNodes) {
      if (n.ends_with_plant && nodes_.count(n.name)) order.push_back(&nodes_[n.name]);
    }
    for (Child* c : order) {
      wait_for_end(*c, grace);
      stop_node(*c, std::chrono::milliseconds(2000));
    }
    if (result_.exit_reason == "completed" && nodes_.count("controller") && nodes_["controller"].exit_status != 0 &&
        !faults_.down("controller")) {
      result_.exit_reason = describe("controller", nodes_["controller"]);
    }
    for (auto& [name, c] : nodes_) {  // the CAN bus' nodes that run until told (escs, escN)
      const config::RunNode& n = *config::run_node(name);
      if (n.on_can_bus && !n.ends_with_plant) stop_node(c, std::chrono::milliseconds(2000));
    }
    if (segment_) segment_->shut_down();
    if (nodes_.count("ground_station")) stop(nodes_["ground_station"], std::chrono::milliseconds(10000));
    if (is_remote(rc_, "ground_station")) wait_for_remote_recorder();
    progress_->pump();
    progress_->finish();
    // What the nodes killed on purpose (drill faults) or after the grace left; the ports of
    // this run's domain too (its claim, still held, keeps clean_stale_shm away from them).
    clean_stale_shm();
    clean_domain_ports(rc_.domain_id);
  }

  // A ground station started by hand ends on its own after the others (RunOptions::ends_with_run);
  // when it shares this run directory (same host, or a shared file system), its stats, written
  // once the log is closed, say so. On another host its log stays there.
  void wait_for_remote_recorder() {
    const std::string stats = rc_.run_dir + "/ground_station_stats.json";
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (!std::filesystem::exists(stats) && Clock::now() < deadline && !g_interrupted)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!std::filesystem::exists(stats) && !quiet_)
      std::cerr << "  the ground station (started by hand) wrote no " << stats << ": its run.hlog is where it ran\n";
  }

  // Lets `c` end on its own within `grace` (still forwarding the plant's progress).
  void wait_for_end(Child& c, std::chrono::milliseconds grace) {
    const auto deadline = Clock::now() + grace;
    while (c.running && Clock::now() < deadline && !g_interrupted) {
      poll_node(c);
      progress_->pump();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  const config::RunConfig& rc_;
  const bool quiet_;
  const std::string bin_;
  const std::vector<std::string> args_;
  const std::vector<std::string> names_;
  const std::vector<int> cpus_ = allowed_cpus();
  FaultScheduler faults_;
  std::optional<CanSegment> segment_;   // HIL with the CAN segment in the vcan sandbox
  std::map<std::string, Child> nodes_;  // every node but the plant, by name
  Child plant_, babbler_;
  int restarts_ = 0;                  // DDS nodes restarted so far
  std::optional<Progress> progress_;  // opened once the plant runs
  SessionResult result_;
};

}  // namespace

SessionResult run_session(const config::RunConfig& rc, int n_rotors, bool quiet) {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_interrupted = true; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // What earlier runs killed with SIGKILL left in /dev/shm goes first.
  if (const int n = clean_stale_shm(); n > 0 && !quiet) std::cerr << "  removed " << n << " stale Fast DDS files from /dev/shm\n";
  return Session(rc, n_rotors, quiet).run();
}

}  // namespace hil::launch
