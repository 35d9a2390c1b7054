// `hil fly` end to end: real processes (hil-plant, hil-controller, hil-ground-station) over
// real DDS on the loopback profile, each run on its own DDS domain.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include "test_util.hpp"

#include <fcntl.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

using hil::test::Result;
Result run(const std::string& args, const std::string& cwd = "") { return hil::test::run_hil(args, cwd); }

// Removed when the test process ends, pass or fail (test_util.hpp).
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-fly", name); }

nlohmann::json summary(const fs::path& run_dir) {
  std::ifstream in(run_dir / "summary.json");
  EXPECT_TRUE(in.good()) << run_dir;
  return nlohmann::json::parse(in);
}

// The fly output's last line is the run directory.
std::string last_line(const std::string& out) {
  std::string s = out;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s.substr(s.rfind('\n') + 1);
}

// Starts `hil ARGS` (space-separated, no quoting) in the background, output to out_file;
// returns the pid of the hil process itself.
pid_t start_fly(const std::string& args, const fs::path& out_file) {
  std::vector<std::string> words = {HIL_BINARY};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    execv(HIL_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// pgrep-like: the pid of a node process whose command line mentions `run_dir`.
pid_t find_node(const std::string& exe_name, const fs::path& run_dir) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(exe_name) != std::string::npos && cmdline.find(run_dir.string()) != std::string::npos) {
      return std::stoi(pid);
    }
  }
  return -1;
}

pid_t wait_for_node(const std::string& exe_name, const fs::path& run_dir) {
  for (int i = 0; i < 200; ++i) {
    if (const pid_t p = find_node(exe_name, run_dir); p > 0) return p;
    std::this_thread::sleep_for(50ms);
  }
  return -1;
}

// Waits for a child with a timeout; returns its exit code, or -1 after killing it.
int wait_exit(pid_t pid, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(50ms);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

}  // namespace

// Thesis Sec. 7.3 on the tilted quadrotor with 15 N saturation: final error < 0.1 m and
// speed < 0.05 m/s, Psi < 1 throughout standard and complex, reorient from Psi(0) ~ 0.985.
TEST(Fly, ThesisManoeuvresConvergeOnTheTiltedQuad) {
  for (const std::string m : {"standard", "complex", "reorient"}) {
    SCOPED_TRACE(m);
    const fs::path dir = fresh_dir(m);
    const Result r = run("fly tilted-quad --manoeuvre " + m + " --quiet --run-dir " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(last_line(r.out), dir.string());
    const auto s = summary(dir);
    EXPECT_EQ(s["exit_reason"], "completed");
    EXPECT_LT(s["final_position_error_m"].get<double>(), 0.1);
    EXPECT_LT(s["final_speed_mps"].get<double>(), 0.05);
    if (m == "reorient") {
      EXPECT_NEAR(s["initial_psi"].get<double>(), 0.985, 0.02);
    } else {
      EXPECT_LT(s["max_psi"].get<double>(), 1.0);
    }
    for (const char* key : {"sim_s", "wall_s", "realtime_factor", "max_psi"}) EXPECT_TRUE(s.contains(key)) << key;
    EXPECT_TRUE(s["log"]["clean_close"].get<bool>());
  }
}

// Full actuation: the Tilt-Hex hovers at a point while holding a 10 deg roll.
TEST(Fly, TiltHexHoldsATenDegreeRoll) {
  const fs::path dir = fresh_dir("tilt-hex-roll");
  const Result r = run("fly tilt-hex --to 0,0,1 --roll 10 --duration 8 --quiet --run-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto s = summary(dir);
  EXPECT_LT(s["final_position_error_m"].get<double>(), 0.05);
  EXPECT_NEAR(s["final_rpy_deg"][0].get<double>(), 10.0, 0.5);
  EXPECT_LT(s["final_attitude_error_to_reference_deg"].get<double>(), 0.5);
}

// Lockstep: the same command twice gives byte-identical state records.
TEST(Fly, LockstepRunsAreDeterministic) {
  std::string csv[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path dir = fresh_dir("det-" + std::to_string(k));
    const Result r = run("fly tilt-hex --manoeuvre hover --duration 3 --seed 7 --quiet --run-dir " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const Result e = run("log export " + (dir / "run.hlog").string() + " --topic hil/vehicle_state --raw --out " +
                         (dir / "state.txt").string());
    ASSERT_EQ(e.exit_code, 0) << e.out;
    std::ifstream in(dir / "state.txt");
    std::string line, header;
    std::getline(in, header);
    // Drop the recorder's receive time (column 1): the rest is the sample as published.
    while (std::getline(in, line)) csv[k] += line.substr(line.find(',') + 1) + "\n";
  }
  EXPECT_GT(csv[0].size(), 1000u);
  EXPECT_EQ(csv[0], csv[1]);
}

TEST(Fly, AirframeThatCannotHoverIsRefused) {
  const fs::path dir = fresh_dir("refuse");
  fs::create_directories(dir);
  // Seed 000 Prop. 3: a quadrotor with spins +,+,-,- cannot hover statically.
  std::ofstream(dir / "prop3.yaml") << R"(mass_kg: 1.0
inertia_kgm2: [0.01, 0.01, 0.02]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 1000}
rotors:
  - {position_m: [0.2, 0, 0], axis: [0, 0, 1], spin: cw}
  - {position_m: [0, 0.2, 0], axis: [0, 0, 1], spin: cw}
  - {position_m: [-0.2, 0, 0], axis: [0, 0, 1], spin: ccw}
  - {position_m: [0, -0.2, 0], axis: [0, 0, 1], spin: ccw}
)";
  const Result r = run("fly " + (dir / "prop3.yaml").string() + " --manoeuvre hover");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("is not statically hoverable: rank F2 = 2 < 3"), std::string::npos) << r.out;
}

// A frozen controller (SIGSTOP) is noticed by the plant's bounded wait: an event in the
// log, a clear exit status, no hang.
TEST(Fly, FrozenControllerIsDetectedWithoutAHang) {
  const fs::path dir = fresh_dir("frozen");
  const pid_t fly =
      start_fly("fly tilt-hex --manoeuvre hover --duration 300 --quiet --run-dir " + dir.string(), dir.string() + ".out");
  const pid_t ctl = wait_for_node("hil-controller", dir);
  ASSERT_GT(ctl, 0);
  std::this_thread::sleep_for(1500ms);
  kill(ctl, SIGSTOP);
  const int code = wait_exit(fly, 40s);
  kill(ctl, SIGCONT);
  EXPECT_EQ(code, 3);
  const auto s = summary(dir);
  EXPECT_NE(s["exit_reason"].get<std::string>().find("plant exited with status 3"), std::string::npos) << s.dump();
  const Result events = run("log events " + (dir / "run.hlog").string());
  EXPECT_NE(events.out.find("no rotor command from the controller"), std::string::npos) << events.out;
}

// A SIGKILLed controller ends the run at once with the reason; nothing is left running.
TEST(Fly, KilledControllerEndsTheRunWithTheReason) {
  const fs::path dir = fresh_dir("killed");
  const pid_t fly =
      start_fly("fly tilt-hex --manoeuvre hover --duration 300 --quiet --run-dir " + dir.string(), dir.string() + ".out");
  const pid_t ctl = wait_for_node("hil-controller", dir);
  ASSERT_GT(ctl, 0);
  std::this_thread::sleep_for(1500ms);
  kill(ctl, SIGKILL);
  EXPECT_EQ(wait_exit(fly, 30s), 3);
  EXPECT_EQ(summary(dir)["exit_reason"], "controller killed by signal 9 (Killed)");
  EXPECT_EQ(find_node("hil-plant", dir), -1);
  EXPECT_EQ(find_node("hil-ground-station", dir), -1);
}

// Killing the ground station with SIGKILL mid-run leaves a log that still reads up to the
// last flushed record.
TEST(Fly, LogOfAKilledGroundStationStillReads) {
  const fs::path dir = fresh_dir("gs-killed");
  const pid_t fly =
      start_fly("fly tilt-hex --manoeuvre hover --duration 300 --quiet --run-dir " + dir.string(), dir.string() + ".out");
  const pid_t gs = wait_for_node("hil-ground-station", dir);
  ASSERT_GT(gs, 0);
  std::this_thread::sleep_for(3s);
  kill(gs, SIGKILL);
  EXPECT_EQ(wait_exit(fly, 30s), 3);
  const Result info = run("log info " + (dir / "run.hlog").string());
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("clean close: no"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("hil/vehicle_state"), std::string::npos);
  const auto s = summary(dir);
  EXPECT_GT(s["log"]["samples"]["hil/vehicle_state"].get<int>(), 100);
}

TEST(Fly, RealtimeRunReportsControlJitter) {
  const fs::path dir = fresh_dir("realtime");
  const Result r =
      hil::test::run_hil_in_real_time("fly tilt-hex --manoeuvre hover --duration 2 --realtime --quiet --run-dir " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto s = summary(dir);
  EXPECT_NEAR(s["realtime_factor"].get<double>(), 1.0, 0.1);
  EXPECT_NEAR(s["control_period_jitter_us"]["p50"].get<double>(), 2000.0, 300.0);
  EXPECT_LT(s["final_position_error_m"].get<double>(), 0.1);
}

TEST(Fly, BadOptionsAreRefused) {
  EXPECT_EQ(run("fly tilt-hex").exit_code, 2);
  EXPECT_NE(run("fly tilt-hex --manoeuvre loop").out.find("unknown manoeuvre 'loop'"), std::string::npos);
  EXPECT_NE(run("fly tilt-hex --to 1,2 ").exit_code, 0);
  EXPECT_NE(run("fly tilt-hex --manoeuvre hover --domain 999").out.find("DDS domain ids are 0-232"), std::string::npos);
}

// Ctrl-C: the launcher stops every node, keeps what was recorded, exits 130.
TEST(Fly, InterruptStopsEveryNode) {
  const fs::path dir = fresh_dir("interrupt");
  const pid_t fly =
      start_fly("fly tilt-hex --manoeuvre hover --duration 300 --quiet --run-dir " + dir.string(), dir.string() + ".out");
  ASSERT_GT(wait_for_node("hil-plant", dir), 0);
  std::this_thread::sleep_for(2s);
  kill(fly, SIGINT);
  EXPECT_EQ(wait_exit(fly, 30s), 130);
  EXPECT_EQ(summary(dir)["exit_reason"], "interrupted");
  for (const char* node : {"hil-plant", "hil-controller", "hil-ground-station"}) EXPECT_EQ(find_node(node, dir), -1) << node;
}

// An intruder on the run's domain (issue 16, without DDS Security): a second hil-controller
// started by hand on a running hover's domain. The plant names it (the topic, its owner, the
// intruder's participant) as an "intruder" event and ends the run with exit status 3, and
// the summary says why; the run does not report `completed`.
TEST(Fly, ASecondControllerOnTheRunsDomainStopsTheRunAndIsNamed) {
  const fs::path dir = fresh_dir("intruder");
  Result fly;
  std::thread flight([&] { fly = run("fly tilt-hex --manoeuvre hover --duration 60 --run-dir " + dir.string()); });
  auto file_has = [](const fs::path& p, const std::string& what) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {}).find(what) != std::string::npos;
  };
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (!file_has(dir / "plant.log", "ready after") && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  const std::string controller = (fs::path(HIL_BINARY).parent_path() / "hil-controller").string();
  const std::string rogue = "timeout 60 '" + controller + "' --run-config '" + (dir / "config.yaml").string() + "' > '" +
                            (dir / "rogue.log").string() + "' 2>&1";
  const int rogue_status = std::system(rogue.c_str());  // it ends with the plant
  flight.join();
  EXPECT_EQ(fly.exit_code, 3) << fly.out;
  const std::string named = "intruder: hil/rotor_command (owner: controller): a second participant named 'controller' (GUID prefix ";
  EXPECT_NE(fly.out.find("stopped because plant: " + named), std::string::npos) << fly.out;
  const auto s = summary(dir);
  EXPECT_LT(s["sim_s"].get<double>(), 60.0) << s.dump(2);
  EXPECT_NE(s["stopped_because"].get<std::string>().find(named), std::string::npos) << s.dump(2);
  const Result ev = run("log events " + (dir / "run.hlog").string());
  EXPECT_NE(ev.out.find("intruder"), std::string::npos) << ev.out;
  EXPECT_NE(WEXITSTATUS(rogue_status), 124) << "the rogue controller did not end with the run";
}
