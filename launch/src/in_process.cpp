#include "hil/launch/in_process.hpp"

#include <malloc.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "hil/controller/controller_node.hpp"
#include "hil/ground_station/ground_station.hpp"
#include "hil/node/in_process.hpp"
#include "hil/plant/plant_node.hpp"

namespace hil::launch {

namespace {

using Clock = std::chrono::steady_clock;

std::string refused(const std::string& what) {
  return "--in-process cannot carry out " + what + ": drop --in-process (the DDS lane of processes runs it)";
}

std::string refused_fault(const config::Fault& f) {
  char t[32];
  std::snprintf(t, sizeof t, "%g", f.t_s);
  return std::string("the ") + config::to_string(f.kind) + " fault" + (f.node.empty() ? "" : " of " + f.node) + " at t = " + t +
         " s";
}

// The progress line of the DDS lane's launcher (Progress in session.cpp), from the plant.
class InProcessProgress {
 public:
  InProcessProgress(bool quiet, double duration_s) : quiet_(quiet), tty_(isatty(STDERR_FILENO)), duration_s_(duration_s) {}
  void update(double sim_s) {
    if (quiet_ || (++rounds_ & 1023u) != 0) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(tty_ ? 200 : 5000)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - t0_).count();
    std::fprintf(stderr, "%s  sim %6.2f / %.2f s  wall %6.2f s  real-time factor %5.1f (in process)%s", tty_ ? "\r" : "", sim_s,
                 duration_s_, wall, wall > 0 ? sim_s / wall : 0.0, tty_ ? "" : "\n");
    shown_ = true;
  }
  void finish() const {
    if (tty_ && shown_) std::fputs("\n", stderr);
  }

 private:
  const bool quiet_, tty_;
  const double duration_s_;
  const Clock::time_point t0_ = Clock::now();
  Clock::time_point last_ = t0_;
  std::uint64_t rounds_ = 0;
  bool shown_ = false;
};

// The reason a run did not complete, worded as the DDS lane words a node process' end.
std::string exit_reason(const node::InProcessRun::Result& r, const std::vector<std::string>& names) {
  if (!r.ready) return "plant exited with status 3: " + r.not_ready;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (r.exit_codes[i] != 0) return names[i] + " exited with status " + std::to_string(r.exit_codes[i]);
  }
  return "completed";
}

}  // namespace

std::string in_process_refusal(const config::RunConfig& rc) {
  // The faults first: a drill's is the most telling reason.
  for (const config::Fault& f : rc.faults) {
    if (f.info().cls == config::FaultClass::kProcess)
      return refused(refused_fault(f) + " (it kills or freezes a node process)");
    if (f.needs_can_bus()) return refused(refused_fault(f) + " (it needs the CAN bus, HIL)");
  }
  if (rc.wiring == config::Wiring::kHil)
    return refused("HIL wiring (the CAN bridge and the virtual ESCs are processes on a SocketCAN bus; --sil flies it without)");
  if (rc.time_mode != config::TimeMode::kLockstep)
    return refused("a real-time run (in process the clock is simulated: lockstep only)");
  if (!rc.controller_command.empty()) return refused("a controller of your own ('" + rc.controller_command + "' is a process)");
  if (!rc.remote_nodes.empty()) return refused("nodes started by hand (--remote)");
  if (!rc.security_dir.empty()) return refused("DDS Security (--secure): there is no DDS in process");
  return "";
}

SessionResult run_in_process(const config::RunConfig& rc, bool quiet) {
  const auto t0 = Clock::now();
  // The analyses' linear programs (Clp) allocate and free large arrays by the thousand: with
  // glibc's defaults every free trims the heap and the next allocation grows it again (brk
  // and page faults were half the nodes' start-up, 0.25 -> 0.1 s). This process is the run's.
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  SessionResult result;
  result.in_process = true;
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_interrupted = true; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (const std::string why = in_process_refusal(rc); !why.empty()) {
    result.exit_reason = why;
    return result;
  }
  std::ofstream plant_log(rc.run_dir + "/plant.log"), controller_log(rc.run_dir + "/controller.log"),
      gs_log(rc.run_dir + "/ground_station.log");
  node::MemoryBus bus;
  node::Ports plant_ports(bus), controller_ports(bus), gs_ports(bus);
  node::Lifecycle plant_state(plant_ports, node::NodeName::kPlant);
  node::Lifecycle controller_state(controller_ports, node::NodeName::kController);
  std::optional<node::Lifecycle> gs_state;
  node::InProcessRun run(bus, rc.run_dir);
  std::optional<config::LoadedRun> loaded;  // the nodes' one loaded run
  std::optional<plant::PlantNode> plant;
  std::optional<controller::ControllerNode> controller;
  std::optional<ground_station::GroundStationNode> recorder;
  std::vector<std::string> names = {"plant", "controller"};
  try {
    // The recorder's inputs first: it hears every sample from the first on.
    if (rc.ground_station) {
      gs_state.emplace(gs_ports, node::NodeName::kGroundStation);
      recorder.emplace(rc, node::Wiring::of(rc), gs_ports, gs_log);
      names.push_back("ground_station");
    }
    loaded.emplace(config::load_run(rc));
    plant.emplace(*loaded, plant_ports, plant_state, plant_log, run.clock(), Clock::now);
    controller.emplace(*loaded, controller_ports, controller_log);
  } catch (const std::exception& e) {
    result.exit_reason = std::string("cannot start the nodes: ") + e.what();
    return result;
  }
  run.add(*plant, plant_ports, plant_state, node::NodeName::kPlant, true, plant_log);
  run.add(*controller, controller_ports, controller_state, node::NodeName::kController, true, controller_log);
  if (recorder) run.add(*recorder, gs_ports, *gs_state, node::NodeName::kGroundStation, false, gs_log);
  const auto t1 = Clock::now();
  result.startup_s = std::chrono::duration<double>(t1 - t0).count();
  InProcessProgress progress(quiet, rc.duration_s);
  const node::InProcessRun::Result r =
      run.run(g_interrupted, std::chrono::hours(24), [&] { progress.update(1e-9 * static_cast<double>(plant->sim_time_ns())); });
  progress.finish();
  if (recorder) recorder->close_log();
  plant_log << "plant: " << 1e-9 * static_cast<double>(plant->body().time_ns()) << " s simulated in " << plant->wall_s()
            << " s wall (in process), exit " << r.exit_codes.front() << std::endl;
  if (recorder)
    gs_log << "ground station: recorded " << recorder->recorded() << " samples into " << recorder->path() << std::endl;
  result.flight_s = std::chrono::duration<double>(Clock::now() - t1).count();
  result.exit_reason = g_interrupted ? "interrupted" : exit_reason(r, names);
  result.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace hil::launch
