// HIL over DroneCAN: hil fly --hil runs plant, controller, CAN bridge, one virtual ESC per
// rotor and the ground station on a real SocketCAN vcan0 (inside the user-mode-Linux vcan
// sandbox when this kernel has no CAN), in lockstep.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "drill_util.hpp"

namespace fs = std::filesystem;

namespace {
// Removed when the test process ends, pass or fail (test_util.hpp).
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-hil", name); }

using hil::test::has_event;
using hil::test::read_json;
using hil::test::run_drill;
}  // namespace

TEST(Hil, TiltHexHoversOverDroneCanAndIsDeterministic) {
  std::string states[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path dir = fresh_dir("hover-" + std::to_string(k));
    const auto r = hil::test::run_hil("fly tilt-hex --manoeuvre hover --duration 1 --hil --quiet --run-dir " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto s = read_json(dir / "summary.json");
    EXPECT_EQ(s["wiring"], "hil");
    EXPECT_LT(s["final_position_error_m"].get<double>(), 0.05) << s.dump(2);
    // The bus carried real traffic within the 1 Mbit/s budget, from the configured ESCs only.
    EXPECT_GT(s["can_bus_load"].get<double>(), 0.3);
    EXPECT_LT(s["can_bus_load"].get<double>(), 0.8);
    EXPECT_EQ(s["can"]["foreign_frames"], 0);
    EXPECT_EQ(s["can"]["rx_bad_crc"], 0);
    EXPECT_GT(s["can"]["status_per_s"].get<double>(), 500.0);  // 6 ESCs x 100 Hz
    EXPECT_GT(s["log"]["samples"]["hil/can_frames"].get<int>(), 400);
    // The logged bus exports to candump's log format (canplayer replays it).
    const auto d = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/can_frames --candump --out " +
                                      (dir / "bus.log").string());
    ASSERT_EQ(d.exit_code, 0) << d.out;
    std::ifstream bus(dir / "bus.log");
    std::string first;
    std::getline(bus, first);
    EXPECT_EQ(first.find("vcan0 "), first.find(')') + 2) << first;  // "(1734170000.123456) vcan0 0804070A#..."
    EXPECT_NE(first.find('#'), std::string::npos) << first;
    // Telemetry: every ESC online and spinning near hover.
    const auto e = hil::test::run_hil("log export " + (dir / "run.hlog").string() +
                                      " --topic hil/esc_telemetry --csv --out " + (dir / "esc.csv").string());
    ASSERT_EQ(e.exit_code, 0) << e.out;
    std::ifstream csv(dir / "esc.csv");
    std::string header, line, last;
    std::getline(csv, header);
    while (std::getline(csv, line)) last = line;
    EXPECT_NE(header.find("rotor5_omega_radps"), std::string::npos);
    EXPECT_FALSE(last.empty());
    const auto x = hil::test::run_hil("log export " + (dir / "run.hlog").string() +
                                      " --topic hil/vehicle_state --raw --out " + (dir / "state.txt").string());
    ASSERT_EQ(x.exit_code, 0) << x.out;
    std::ifstream in(dir / "state.txt");
    std::getline(in, line);
    while (std::getline(in, line)) states[k] += line.substr(line.find(',') + 1) + "\n";
  }
  EXPECT_GT(states[0].size(), 1000u);
  EXPECT_EQ(states[0], states[1]);  // lockstep HIL: byte-identical state records
}

// Interop with the standard tools while a HIL run is live: candump sees the traffic, and a
// foreign node flooding random frames (cangen) plus a hand-made cansend frame neither crash
// nor stall the bridge or the ESCs; the counters show what was rejected.
TEST(Hil, CandumpSeesTheBusAndForeignTrafficIsRejected) {
  const fs::path dir = fresh_dir("interop");
  fs::create_directories(dir);
  const std::string script = std::string(HIL_SOURCE_DIR) + "/sandbox/run-in-vcan-sandbox";
  const std::string inner =
      "candump -L vcan0 > " + (dir / "candump.log").string() + " & dump=$!; "
      "(sleep 6; cangen vcan0 -e -g 1 -n 4000 -I 1F000063) & "  // node 99, random payloads
      "(sleep 7; cansend vcan0 0804063D#C0) & "                 // a RawCommand tail from node 61
      + std::string(HIL_BINARY) + " fly tilt-hex --manoeuvre hover --duration 2 --hil --quiet --run-dir " +
      (dir / "run").string() + "; rc=$?; kill $dump; exit $rc";
  const std::string cmd = script + " -- sh -c '" + inner + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  size_t got = 0;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, got);
  ASSERT_EQ(pclose(p), 0) << out;
  const auto s = read_json(dir / "run" / "summary.json");
  EXPECT_LT(s["final_position_error_m"].get<double>(), 0.05) << s.dump(2);
  EXPECT_GT(s["can"]["foreign_frames"].get<int>(), 100) << s["can"].dump();
  std::ifstream dump(dir / "candump.log");
  const std::string log((std::istreambuf_iterator<char>(dump)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("vcan0 0804070A#"), std::string::npos) << "no RPMCommand from the bridge in candump";
  EXPECT_NE(log.find("vcan0 1F000063#"), std::string::npos) << "no cangen frame in candump";
}

// Process and bus faults of the shipped HIL drills (issue 5), each a real session in the
// sandbox: processes, DDS, DroneCAN on vcan0, the runner killing and restarting nodes.

// A killed ESC process goes silent on the bus: the controller takes it for a rotor loss
// (silence: 100 ms, well within 300 ms), switches to the failed controller and the Tilt-Hex
// stays airborne; the ESC restarted 2 s later rejoins the bus, the rotors come back and the
// vehicle settles in static hover.
TEST(HilDrill, KilledEscIsALossDetectedWithin300msAndRecovered) {
  const fs::path dir = fresh_dir("esc-kill");
  const auto r = run_drill("tilt-hex-esc-kill --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  ASSERT_TRUE(r["detection_latency_s"].is_number()) << r.dump(2);
  EXPECT_LE(r["detection_latency_s"].get<double>(), 0.3);
  EXPECT_NE(r["detection"].get<std::string>().find("rotor 1"), std::string::npos) << r["detection"];
  EXPECT_TRUE(has_event(r, "switched_to_failed")) << r["events"].dump(1);
  // Airborne throughout: the 100 ms of silence before the detection, with the rotor coasting
  // unanswered, cost about 1 m in our runs (a failure flag is seen within 10 ms: ~0.3 m).
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 2.0);
  EXPECT_FALSE(r["on_ground"].get<bool>());
  bool restarted = false;
  for (const auto& e : r["executed_by_runner"]) restarted |= e.dump().find("restart esc1") != std::string::npos;
  EXPECT_TRUE(restarted) << r["executed_by_runner"].dump();
  EXPECT_GT(r["final_rotor_speeds_radps"][0].get<double>(), 100.0) << "rotor 1 back after the ESC restart";
}

// Without the bridge no command reaches the bus: every ESC zeroes its output after its
// 200 ms timeout, the plant gets no telemetry, and the drill reports the loss.
TEST(HilDrill, KilledBridgeZeroesEveryEscAndTheDrillReportsTheLoss) {
  const fs::path dir = fresh_dir("bridge-kill");
  const auto r = run_drill("tilt-hex-bridge-kill --quiet", dir);
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  EXPECT_NE(r["verdict_reason"].get<std::string>().find("no ESC telemetry from the CAN bridge"), std::string::npos)
      << r["verdict_reason"];
  for (int i = 0; i < 6; ++i) {
    const auto s = read_json(dir / ("esc" + std::to_string(i) + "_stats.json"));
    EXPECT_GE(s["command_timeouts"].get<int>(), 1) << "ESC " << i << ": " << s.dump();
  }
}

// A foreign node flooding the bus (cangen -g 0) for a second: the ESCs and the bridge ignore
// and count its frames, and the Tilt-Hex stays in static hover.
TEST(HilDrill, BabblingNodeIsSurvived) {
  const fs::path dir = fresh_dir("babble");
  const auto r = run_drill("tilt-hex-babble --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_GT(r["can"]["foreign_frames"].get<int>(), 100) << r["can"].dump();
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.1);
}

// 10 % of the command and ESC frames lost for 3 s: the bridge counts them, the controller
// takes no rotor for lost, and the Tilt-Hex stays in static hover.
TEST(HilDrill, TenPercentFrameLossIsSurvived) {
  const fs::path dir = fresh_dir("can-loss");
  const auto r = run_drill("tilt-hex-can-loss --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  const double lost = r["can"]["injected_lost_frames"].get<double>();
  const double frames = r["can"]["tx_frames"].get<double>() + r["can"]["rx_frames"].get<double>();
  EXPECT_GT(lost, 0.05 * frames * 3.0 / 7.0) << r["can"].dump();  // ~10 % over 3 s of the 7 s
  EXPECT_FALSE(has_event(r, "loss_detected")) << r["events"].dump(1);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.1);
}
