// Real time that tells the truth (issue 18): the plant counts its late ticks, a run past the
// tolerance ends with exit status 3 and "real time not held" (never a silent "completed"),
// physics takes its fixed substeps whatever the wall-clock delay (a dropped vehicle rests on
// the ground), and real time over HIL in the vcan sandbox is refused unless asked for.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "drill_util.hpp"

namespace fs = std::filesystem;
using hil::test::read_json;
using hil::test::run_hil;

namespace {
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-realtime", name); }

// Every rotor of the Tilt-Hex fails at t = 0, 1 m above the ground: free fall onto the plane.
fs::path drop_drill(const std::string& time_mode) {
  const fs::path f = hil::test::scratch_dir("hil-realtime") / ("drop-" + time_mode + ".yaml");
  std::ofstream(f)
      << "name: drop-" << time_mode << "\nairframe: tilt-hex\nwiring: sil\ntime_mode: " << time_mode
      << "\nduration_s: 2\nstart_W_m: [0, 0, 1]\nfaults:\n  - {at_s: 0, kind: rotor_fail, rotors: [1, 2, 3, 4, 5, 6]}\n";
  return f;
}

// A run either held real time and says so with exit 0, or says "real time not held" with
// the figures and exit 3; nothing in between.
void expect_honest(const hil::test::Result& r, const fs::path& dir) {
  const auto s = read_json(dir / "summary.json");
  ASSERT_TRUE(s.contains("realtime")) << s.dump(2);
  const auto& rt = s["realtime"];
  if (rt["held"].get<bool>()) {
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(s["exit_reason"], "completed");
    EXPECT_LE(rt["deadline_miss_fraction"].get<double>(), rt["tolerance"]["max_late_tick_fraction"].get<double>());
  } else {
    EXPECT_EQ(r.exit_code, 3) << r.out;
    EXPECT_EQ(s["exit_reason"].get<std::string>().rfind("real time not held", 0), 0u) << s["exit_reason"];
    EXPECT_NE(r.out.find("real time not held"), std::string::npos) << r.out;
    EXPECT_GT(rt["deadline_misses"].get<double>() + rt["late_commands"].get<double>(), 0.0) << rt.dump();
  }
}
}  // namespace

// Seed 000's plant: nothing but gravity and the ground, in lockstep and at wall-clock pace.
TEST(Realtime, DroppedVehicleRestsOnTheGroundInLockstepAndInRealTime) {
  for (const std::string mode : {"lockstep", "realtime"}) {
    const fs::path dir = fresh_dir("drop-" + mode);
    const auto r = run_hil("drill " + drop_drill(mode).string() + " --quiet --run-dir " + dir.string());
    ASSERT_TRUE(fs::exists(dir / "plant_stats.json")) << r.out;
    const auto p = read_json(dir / "plant_stats.json");
    const auto cfg = read_json(dir / "summary.json");
    EXPECT_TRUE(p["on_ground"].get<bool>()) << mode << ": " << p.dump(2);
    // The ground plane is 1 m below the start (z = 0): the body rests on it, a few cm above.
    EXPECT_GT(p["final_z_m"].get<double>(), -0.01) << mode;
    EXPECT_LT(p["final_z_m"].get<double>(), 0.3) << mode;
    if (mode == "realtime") expect_honest(r, dir);
  }
}

// A real-time SIL hover with two CPU hogs beside it on this 2-core machine: it holds its
// deadlines or fails loudly with the figures.
TEST(Realtime, HoverWithACpuHogHoldsRealTimeOrSaysItDidNot) {
  std::vector<pid_t> hogs;
  for (int i = 0; i < 2; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {  // a busy loop in its own process group, never outliving the test
      setpgid(0, 0);
      freopen("/dev/null", "w", stdout);
      freopen("/dev/null", "w", stderr);
      execl("/usr/bin/timeout", "timeout", "60", "sh", "-c", "while :; do :; done", static_cast<char*>(nullptr));
      _exit(127);
    }
    setpgid(pid, pid);
    hogs.push_back(pid);
  }
  const fs::path dir = fresh_dir("hog");
  const auto r = run_hil("fly tilt-hex --manoeuvre hover --duration 3 --realtime --quiet --run-dir " + dir.string());
  for (pid_t p : hogs) {
    kill(-p, SIGKILL);  // timeout and its shell
    waitpid(p, nullptr, 0);
  }
  expect_honest(r, dir);
  // What the nodes published against what the log kept is in the summary.
  const auto s = read_json(dir / "summary.json");
  EXPECT_TRUE(s["log_kept"].contains("hil/rotor_command")) << s.dump(2);
}

// Real time over HIL where only the sandbox has CAN: refused up front, with the reason.
TEST(Realtime, RealTimeHilInTheSandboxIsRefusedWithoutTheOverride) {
  if (access("/sys/module/vcan", F_OK) == 0) GTEST_SKIP() << "this kernel has vcan: real-time HIL runs natively";
  const auto r = run_hil("fly tilt-hex --manoeuvre hover --duration 1 --realtime --hil --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--realtime-anyway"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sandbox"), std::string::npos) << r.out;
}

// ... and with the override it runs, says so, and judges real time truthfully: the sandbox's
// bus usually cannot keep up (the bridge supersedes a quarter of the commands: "real time not
// held", exit status 3), but a 1 s hover now and then does (exit 0); the verdict must be the
// one the nodes' own figures give (README "Real time": at most 5 % of the ticks late, none by
// more than 50 ms, at most 5 % of the commands superseded).
TEST(Realtime, RealTimeHilInTheSandboxWithTheOverrideIsJudgedOnItsFigures) {
  if (access("/sys/module/vcan", F_OK) == 0) GTEST_SKIP() << "this kernel has vcan: real-time HIL runs natively";
  const fs::path dir = fresh_dir("hil-anyway");
  const auto r =
      run_hil("fly tilt-hex --manoeuvre hover --duration 1 --realtime --hil --realtime-anyway --quiet --run-dir " + dir.string());
  const auto s = read_json(dir / "summary.json");
  ASSERT_TRUE(s.is_object()) << r.out;
  EXPECT_TRUE(s["realtime"]["override"].get<bool>());
  const auto plant = read_json(dir / "plant_stats.json"), bridge = read_json(dir / "bridge_stats.json");
  const double ticks = 500.0;  // 1 s at 500 Hz
  const bool held = plant["deadline_misses"].get<double>() <= 0.05 * ticks && plant["max_late_ms"].get<double>() <= 50.0 &&
                    bridge["superseded_commands"].get<double>() <= 0.05 * ticks;
  SCOPED_TRACE(plant.dump() + "\n" + bridge.dump() + "\n" + s["realtime"].dump());
  EXPECT_EQ(s["realtime"]["held"].get<bool>(), held);
  EXPECT_EQ(r.exit_code, held ? 0 : 3) << r.out;
  EXPECT_EQ(s["exit_reason"].get<std::string>().rfind(held ? "completed" : "real time not held", 0), 0u)
      << s["exit_reason"] << "\n" << hil::test::node_logs(dir);
}
