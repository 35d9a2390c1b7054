#include "hil/launch/prepare.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "hil/can/socketcan.hpp"
#include "hil/core/analysis.hpp"
#include "hil/launch/can_segment.hpp"

namespace hil::launch {

namespace fs = std::filesystem;

std::string cannot_hover(const config::AirframeFile& af, const std::string& given_as) {
  const core::AirframeAnalysis analysis = core::analyze_airframe(af.airframe, {}, false);
  const auto& h = analysis.hover;
  if (h.statically_hoverable) return "";
  const std::string why = !h.rank_F2_full      ? "rank F2 = " + std::to_string(analysis.actuation.rank_F2) + " < 3 (11)"
                          : !h.positive_kernel ? "no u > 0 in ker F2 (26), hover margin " + std::to_string(h.hover_margin)
                                               : "no u >= 0 in ker F2 with F1 u != 0 (28)";
  return af.airframe.name + " is not statically hoverable: " + why + " (see: hil analyze " + given_as + ")";
}

std::string make_run_dir(const std::string& requested, const std::string& root, const std::string& stem, std::string& run_dir) {
  std::error_code ec;
  if (requested.empty()) {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
    const std::string base = (fs::path(root) / (std::string(buf) + "-" + stem)).string();
    run_dir = base;
    for (int i = 2; fs::exists(run_dir); ++i) run_dir = base + "-" + std::to_string(i);
  } else if (fs::exists(requested) && !fs::is_empty(requested, ec)) {
    return "--run-dir " + requested + " exists and is not empty";
  } else {
    run_dir = requested;
  }
  fs::create_directories(run_dir, ec);
  if (ec) return "cannot create " + run_dir + ": " + ec.message();
  run_dir = fs::absolute(run_dir).string();
  return "";
}

std::string sandbox_script() {
  const char* home = std::getenv("HIL_HOME");
  return std::string(home != nullptr && *home ? home : HIL_SOURCE_DIR) + "/sandbox/run-in-vcan-sandbox";
}

HilPlacement hil_placement() {
  if (can::socketcan_available() || std::getenv("HIL_SANDBOX") != nullptr) return HilPlacement::kNative;
  const char* segment = std::getenv("HIL_CAN_SEGMENT");
  if (segment != nullptr && std::string(segment) == "off") return HilPlacement::kWholeSandbox;
  return can_make_run_netns() ? HilPlacement::kCanSegment : HilPlacement::kWholeSandbox;
}

bool needs_vcan_sandbox() { return hil_placement() == HilPlacement::kWholeSandbox; }

namespace {

// The sandbox script's command line that runs `argv` (this program's) inside it.
std::vector<std::string> sandbox_command(const std::vector<std::string>& argv, const std::string& iface) {
  std::vector<std::string> args = {sandbox_script(), "--iface", iface, "--", fs::canonical("/proc/self/exe").string()};
  args.insert(args.end(), argv.begin() + (argv.empty() ? 0 : 1), argv.end());
  return args;
}

void exec(std::vector<std::string> args) {
  std::vector<char*> c_args;
  for (auto& a : args) c_args.push_back(a.data());
  c_args.push_back(nullptr);
  execv(c_args[0], c_args.data());
  std::cerr << "hil: error: cannot run " << args[0] << ": " << std::strerror(errno) << "\n";
}

}  // namespace

bool reexec_in_vcan_sandbox(const std::vector<std::string>& argv, const std::string& iface) {
  if (!needs_vcan_sandbox()) return false;
  std::cout.flush();
  exec(sandbox_command(argv, iface));
  return true;
}

int run_in_vcan_sandbox(const std::vector<std::string>& argv, const std::string& iface) {
  const std::vector<std::string> args = sandbox_command(argv, iface);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid == 0) {
    exec(args);
    _exit(2);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return 2;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string realtime_hil_refusal(bool realtime, bool hil, bool anyway) {
  if (!realtime || !hil || anyway) return "";
  if (can::socketcan_available() && std::getenv("HIL_SANDBOX") == nullptr) return "";
  return "real time over HIL needs SocketCAN on this kernel: the bridge and the ESCs would run in the user-mode-Linux vcan "
         "sandbox, which carries the bus at about half of real time, so the bridge would fall behind the controller's commands. "
         "Use lockstep (the default), a machine with vcan or a real CAN interface, or --realtime-anyway to run it and see "
         "real time not held";
}

void allow_for_the_sandbox(config::RunConfig& rc) {
  const bool segment = rc.wiring == config::Wiring::kHil && hil_placement() == HilPlacement::kCanSegment;
  if (segment) rc.motor_wiring = "tcp:" + std::string(RunNetns::kHostAddr) + ":" + std::to_string(RunNetns::kMotorWiringPort);
  if (std::getenv("HIL_SANDBOX") == nullptr && !segment) return;
  rc.peer_timeout_s = std::max(rc.peer_timeout_s, 10.0);
  rc.ready_timeout_s = std::max(rc.ready_timeout_s, 120.0);
  rc.discovery_announcement_s = std::max(rc.discovery_announcement_s, 1.0);
}

}  // namespace hil::launch
