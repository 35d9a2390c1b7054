// HIL over DroneCAN: hil fly --hil runs plant, controller, CAN bridge, one virtual ESC per
// rotor and the ground station on a real SocketCAN vcan0 (inside the user-mode-Linux vcan
// sandbox when this kernel has no CAN), in lockstep.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "drill_util.hpp"

namespace fs = std::filesystem;

namespace {
// Removed when the test process ends, pass or fail (test_util.hpp).
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-hil", name); }

using hil::test::has_event;
using hil::test::read_json;
using hil::test::run_drill;

// A candump -L log (hil log export --candump): its lines, stamps that went back, discovery.
struct BusLog {
  int lines = 0, backwards = 0, node_info_requests = 0, node_info_responses = 0;
  long long worst_backwards_us = 0;
};
BusLog read_bus_log(const fs::path& p) {
  BusLog b;
  std::ifstream in(p);
  std::string line;
  long long last_us = 0;
  while (std::getline(in, line)) {
    ++b.lines;
    const long long us =
        std::stoll(line.substr(1, line.find('.') - 1)) * 1000000 + std::stoll(line.substr(line.find('.') + 1, 6));
    if (us < last_us) {
      ++b.backwards;
      b.worst_backwards_us = std::max(b.worst_backwards_us, last_us - us);
    }
    last_us = us;
    const std::string id = line.substr(line.find(' ') + 7, 8);  // after "vcan0 "
    const unsigned v = static_cast<unsigned>(std::stoul(id, nullptr, 16));
    const bool service = (v >> 7) & 1u, request = (v >> 15) & 1u;
    if (service && ((v >> 16) & 0xFFu) == 1 && request && (v & 0x7Fu) == 10) ++b.node_info_requests;
    if (service && ((v >> 16) & 0xFFu) == 1 && !request && ((v >> 8) & 0x7Fu) == 10) {
      const unsigned tail = static_cast<unsigned>(std::stoul(line.substr(line.size() - 2), nullptr, 16));
      if (tail & 0x40u) ++b.node_info_responses;  // the end of a response transfer
    }
  }
  return b;
}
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
    EXPECT_GT(s["can_vehicle_bus_load_per_sim_s"].get<double>(), 0.3);
    EXPECT_LT(s["can_vehicle_bus_load_per_sim_s"].get<double>(), 0.8);
    EXPECT_GT(s["can_bus_load_per_wall_s"].get<double>(), 0.0);  // lockstep runs slower than real time
    EXPECT_EQ(s["can"]["foreign_frames"], 0);
    EXPECT_EQ(s["can"]["bus_foreign_frames"], 0);
    EXPECT_EQ(s["can"]["rx_bad_crc"], 0);
    EXPECT_EQ(s["can"]["rx_errors"], 0);
    EXPECT_EQ(s["can_frames_not_recorded"], 0);
    EXPECT_GE(s["can"]["node_status_frames"].get<int>(), 1);   // the bridge's own NodeStatus
    EXPECT_GT(s["can"]["status_per_s"].get<double>(), 500.0);  // 6 ESCs x 100 Hz
    EXPECT_GT(s["log"]["samples"]["hil/can_frames"].get<int>(), 400);
    // The logged bus exports to candump's log format (canplayer replays it).
    const auto d = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/can_frames --candump --out " +
                                      (dir / "bus.log").string());
    ASSERT_EQ(d.exit_code, 0) << d.out;
    std::ifstream bus(dir / "bus.log");
    std::string first;
    std::getline(bus, first);
    EXPECT_EQ(first.find("vcan0 "), first.find(')') + 2) << first;  // "(1734170000.123456) vcan0 0704070A#..."
    EXPECT_NE(first.find('#'), std::string::npos) << first;
    // In bus order (canplayer replays it as it was): stamps never go back; the discovery's
    // GetNodeInfo requests (priority 30, service 1, request, to 20..25, from 10) and the
    // ESCs' responses are there; every frame of the bridge's count is in the log.
    const BusLog b = read_bus_log(dir / "bus.log");
    EXPECT_EQ(b.backwards, 0) << b.worst_backwards_us << " us";
    EXPECT_GE(b.node_info_requests, 6);
    EXPECT_GE(b.node_info_responses, 6);
    EXPECT_EQ(b.lines, s["can"]["frames_recorded"].get<int>());
    EXPECT_EQ(b.lines, s["can"]["bus_frames"].get<int>());
    // Telemetry: every ESC online and spinning near hover.
    const auto e = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/esc_telemetry --csv --out " +
                                      (dir / "esc.csv").string());
    ASSERT_EQ(e.exit_code, 0) << e.out;
    std::ifstream csv(dir / "esc.csv");
    std::string header, line, last;
    std::getline(csv, header);
    while (std::getline(csv, line)) last = line;
    EXPECT_NE(header.find("rotor5_omega_radps"), std::string::npos);
    EXPECT_FALSE(last.empty());
    const auto x = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/vehicle_state --raw --out " +
                                      (dir / "state.txt").string());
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
  const std::string inner = "candump -L vcan0 > " + (dir / "candump.log").string() +
                            " & dump=$!; "
                            // Node 99's random payloads for about 4 s from 2 s on, overlapping the
                            // bridge's time on the bus however fast the run starts (from 6 s on, a
                            // 2 s hover had ended before them once the bus ran faster than real time).
                            "(sleep 2; cangen vcan0 -e -g 1 -n 4000 -I 1F000063) & "
                            "(sleep 4; cansend vcan0 0804063D#C0) & "  // a RawCommand tail from node 61
                            + std::string(HIL_BINARY) + " fly tilt-hex --manoeuvre hover --duration 5 --hil --quiet --run-dir " +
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
  EXPECT_NE(log.find("vcan0 0704070A#"), std::string::npos) << "no RPMCommand from the bridge in candump";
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
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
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

// A flight controller's RestartNode (drill fault esc_restart, sent by the bridge): the ESC
// of rotor 1 stops its motor and ignores commands while it initialises (500 ms), saying so
// in its INITIALIZING flag, and answers ok. The controller takes the flag for a loss within
// the 10 ms poll, restarts the rotors only once the ESC obeys again, and recovers (measured:
// detection 12 ms, peak 0.62 m, static hover within 3.5 s; restarting at once, it was lost).
TEST(HilDrill, EscRestartedOverDroneCanIsALossDetectedAtOnceAndRecovered) {
  const fs::path dir = fresh_dir("esc-restart");
  const auto r = run_drill("tilt-hex-esc-restart --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
  ASSERT_TRUE(r["detection_latency_s"].is_number()) << r.dump(2);
  EXPECT_LE(r["detection_latency_s"].get<double>(), 0.02);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 1.0);
  EXPECT_NE(r["detection"].get<std::string>().find("rotor 1"), std::string::npos) << r["detection"];
  bool sent = false;
  for (const auto& e : r["events"]) sent |= e["kind"] == "fault" && e["text"].get<std::string>().rfind("esc_restart rotor 1", 0) == 0;
  EXPECT_TRUE(sent) << r["events"].dump(1);
  const auto esc = read_json(dir / "esc1_stats.json");
  EXPECT_EQ(esc["restarts"], 1) << esc.dump(1);
  EXPECT_GT(esc["commands_while_initializing"].get<int>(), 0) << esc.dump(1);
  const auto bridge = read_json(dir / "bridge_stats.json");
  EXPECT_EQ(bridge["esc_restarts_confirmed"], nlohmann::json::array({1, 0, 0, 0, 0, 0})) << bridge.dump(1);
  EXPECT_EQ(bridge["other_nodes"], nlohmann::json::array()) << "the ESC's answer to the bridge is the vehicle's traffic";
  EXPECT_GT(r["final_rotor_speeds_radps"][0].get<double>(), 100.0) << "rotor 1 runs again";
}

// Every ESC unwired (--unwired: as real ESCs on a bench, no motor wiring): the plant flies
// each rotor on the esc.Status rpm the bridge relays, its motor model driven by the command
// between reports. The default drill still recovers (measured: peak 0.13 m, static hover
// within 1.84 s; wired 0.11 m and 1.86 s). Status at 100 Hz and ticks at 500 Hz: the report a
// tick flies on is 0, 2, 4, 6 or 8 ms old, 4 ms on average.
TEST(HilDrill, UnwiredEscsAreFlownOnTheirTelemetryAndTheDrillRecovers) {
  const fs::path dir = fresh_dir("unwired");
  const auto r = run_drill("tilt-hex-rotor1 --unwired --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
  EXPECT_EQ(r["rotors_on_telemetry"], nlohmann::json::array({1, 2, 3, 4, 5, 6})) << r.dump(2);
  EXPECT_NEAR(r["telemetry_age_ms"]["mean"].get<double>(), 4.0, 0.1);
  EXPECT_NEAR(r["telemetry_age_ms"]["max"].get<double>(), 8.0, 1e-6);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.5);
  EXPECT_LE(r["detection_latency_s"].get<double>(), 0.02);
  const auto plant = read_json(dir / "plant_stats.json");
  for (const auto& w : plant["motor_wiring"]) EXPECT_EQ(w["samples"], 0) << "no motor wiring used: " << w;
  for (const auto& t : plant["rotors_on_telemetry"]) EXPECT_GE(t["reports"].get<int>(), 1900) << t;  // 20 s at 100 Hz
}

// Without the bridge no command reaches the bus: every ESC zeroes its output after its
// 200 ms timeout, the plant gets no telemetry, and the drill reports the loss.
TEST(HilDrill, KilledBridgeZeroesEveryEscAndTheDrillReportsTheLoss) {
  const fs::path dir = fresh_dir("bridge-kill");
  const auto r = run_drill("tilt-hex-bridge-kill --quiet", dir);
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  EXPECT_NE(r["verdict_reason"].get<std::string>().find("no ESC telemetry from the CAN bridge"), std::string::npos)
      << r["verdict_reason"] << "\n" << hil::test::node_logs(dir);
  for (int rotor = 1; rotor <= 6; ++rotor) {  // esc1..esc6, as the node logs
    const auto s = read_json(dir / ("esc" + std::to_string(rotor) + "_stats.json"));
    EXPECT_GE(s["command_timeouts"].get<int>(), 1) << "ESC of rotor " << rotor << ": " << s.dump();
  }
}

// A foreign node flooding the bus (cangen -g 0) for a second: the ESCs and the bridge ignore
// and count its frames, and the Tilt-Hex stays in static hover.
TEST(HilDrill, BabblingNodeIsSurvived) {
  const fs::path dir = fresh_dir("babble");
  const auto r = run_drill("tilt-hex-babble --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
  EXPECT_GT(r["can"]["foreign_frames"].get<int>(), 100) << r["can"].dump();
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.1);
  // Bus load, each named (docs/dronecan.md): the vehicle's own traffic per simulated second
  // stays that of a fault-free run, however fast the babbler floods the bus in wall time.
  EXPECT_GT(r["can_vehicle_bus_load_per_sim_s"].get<double>(), 0.3) << r["can"].dump();
  EXPECT_LT(r["can_vehicle_bus_load_per_sim_s"].get<double>(), 0.8) << r["can"].dump();
  EXPECT_GT(r["can_bus_load_per_wall_s"].get<double>(), 0.0);
  EXPECT_GT(r["can"]["bus_foreign_frames"].get<int>(), 100);
  // Every frame of the flood is in the log, or counted as missing (and said so by hil log info).
  const auto info = hil::test::run_hil("log info " + (dir / "run.hlog").string());
  const auto missing = r["can"]["frames_not_recorded"].get<long long>();
  EXPECT_NE(info.out.find(missing == 0 ? "none missing" : "NOT RECORDED: " + std::to_string(missing)), std::string::npos)
      << info.out;
  const auto d = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/can_frames --candump --out " +
                                    (dir / "bus.log").string());
  ASSERT_EQ(d.exit_code, 0) << d.out;
  const BusLog b = read_bus_log(dir / "bus.log");
  EXPECT_EQ(b.backwards, 0) << b.worst_backwards_us << " us";
  // Frames the socket never got (kernel overrun) are in neither count but in `missing`.
  EXPECT_EQ(b.lines + missing, r["can"]["bus_frames"].get<long long>() + r["can"]["socket_rx_dropped"].get<long long>());
}

// 10 % of the command and ESC frames lost for 3 s: the bridge counts them, the controller
// takes no rotor for lost, and the Tilt-Hex stays in static hover.
TEST(HilDrill, TenPercentFrameLossIsSurvived) {
  const fs::path dir = fresh_dir("can-loss");
  const auto r = run_drill("tilt-hex-can-loss --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
  const double lost = r["can"]["injected_lost_frames"].get<double>();
  const double frames = r["can"]["tx_frames"].get<double>() + r["can"]["rx_frames"].get<double>();
  EXPECT_GT(lost, 0.05 * frames * 3.0 / 7.0) << r["can"].dump();  // ~10 % over 3 s of the 7 s
  EXPECT_FALSE(has_event(r, "loss_detected")) << r["events"].dump(1);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.1);
}

// HIL flies like SIL where only the bus differs (issue 11): the plant flies each rotor on
// its ESC's motor at every physics substep (the motor wiring), so on a fault-free bus the
// default drill gives the same verdict, a peak position error within 15 % and a recovery
// time within 0.5 s of the SIL run; and two lockstep HIL runs give the same bytes.
namespace {
std::string records(const fs::path& dir, const std::string& topic) {
  const fs::path out = dir / (fs::path(topic).filename().string() + ".txt");
  const auto x =
      hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic " + topic + " --raw --out " + out.string());
  EXPECT_EQ(x.exit_code, 0) << x.out;
  std::ifstream in(out);
  std::string line, all;
  std::getline(in, line);                                                        // header
  while (std::getline(in, line)) all += line.substr(line.find(',') + 1) + "\n";  // without the receive time
  return all;
}
}  // namespace

TEST(HilDrill, DefaultDrillFliesLikeSilAndTwoHilRunsAreBitIdentical) {
  const fs::path sil_dir = fresh_dir("fidelity-sil");
  const auto sil = run_drill("tilt-hex-rotor1 --sil --quiet", sil_dir);
  nlohmann::json hil[2];
  std::string state[2], command[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path dir = fresh_dir("fidelity-hil-" + std::to_string(k));
    hil[k] = run_drill("tilt-hex-rotor1 --quiet", dir);
    state[k] = records(dir, "hil/vehicle_state");
    command[k] = records(dir, "hil/rotor_command");
  }
  ASSERT_EQ(sil["verdict"], "recovered") << sil.dump(2);
  EXPECT_EQ(hil[0]["verdict"], sil["verdict"]) << hil[0].dump(2);
  const double peak_sil = sil["peak_position_error_m"], peak_hil = hil[0]["peak_position_error_m"];
  EXPECT_NEAR(peak_hil, peak_sil, 0.15 * peak_sil) << "HIL " << peak_hil << " m, SIL " << peak_sil << " m";
  ASSERT_TRUE(hil[0]["recovery_time_s"].is_number()) << hil[0].dump(2);
  std::printf("measure: tilt-hex-rotor1 recovery time HIL %.3f s, SIL %.3f s; peak position error HIL %.4f m, SIL %.4f m\n",
              hil[0]["recovery_time_s"].get<double>(), sil["recovery_time_s"].get<double>(), peak_hil, peak_sil);
  EXPECT_NEAR(hil[0]["recovery_time_s"].get<double>(), sil["recovery_time_s"].get<double>(), 0.5);
  EXPECT_TRUE(has_event(hil[0], "fault")) << "the plant reports the ESC's fault, as in SIL";
  EXPECT_GT(state[0].size(), 100000u);
  EXPECT_EQ(state[0], state[1]) << "two lockstep HIL runs of one drill must give the same state records";
  EXPECT_EQ(command[0], command[1]) << "... and the same rotor commands";
  EXPECT_EQ(hil[0]["detection_latency_s"], hil[1]["detection_latency_s"]);
}

// The recovery of a drill flown over the bus against the same drill in SIL (issue 33): the
// same verdict, the recovery time (docs/drills.md "Report": on 50 ms medians) within 0.5 s and
// the peak position error within 15 %. The default drill, tilt-hex-rotor1, is checked the same
// way in DefaultDrillFliesLikeSilAndTwoHilRunsAreBitIdentical.
class HilRecoversLikeSil : public ::testing::TestWithParam<const char*> {};

TEST_P(HilRecoversLikeSil, RecoveryTimeWithinHalfASecondAndPeakErrorWithin15Percent) {
  const std::string drill = GetParam();
  const auto sil = run_drill(drill + " --sil --quiet", fresh_dir(drill + "-sil"));
  const auto hil = run_drill(drill + " --hil --quiet", fresh_dir(drill + "-hil"));
  ASSERT_EQ(sil["verdict"], "recovered") << sil.dump(2);
  EXPECT_EQ(hil["verdict"], "recovered") << hil.dump(2);
  ASSERT_TRUE(sil["recovery_time_s"].is_number() && hil["recovery_time_s"].is_number()) << hil.dump(2);
  const double t_sil = sil["recovery_time_s"], t_hil = hil["recovery_time_s"];
  const double peak_sil = sil["peak_position_error_m"], peak_hil = hil["peak_position_error_m"];
  std::printf("measure: %s recovery time HIL %.3f s, SIL %.3f s; peak position error HIL %.4f m, SIL %.4f m\n",
              drill.c_str(), t_hil, t_sil, peak_hil, peak_sil);
  EXPECT_NEAR(t_hil, t_sil, 0.5);
  EXPECT_NEAR(peak_hil, peak_sil, 0.15 * peak_sil);
}

INSTANTIATE_TEST_SUITE_P(Drills, HilRecoversLikeSil, ::testing::Values("tilt-hex-fig9", "y-hex-rotor1"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string name = p.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// rotor_degrade in HIL: the ESC keeps the commanded speed but the propeller loses thrust;
// the plant feels it through the motor wiring as the SIL plant does (same verdict, final
// offset within 15 %), and reports the fault.
TEST(HilDrill, DegradedRotorLosesThrustInHilAsInSil) {
  const fs::path sil_dir = fresh_dir("degrade-sil"), hil_dir = fresh_dir("degrade-hil");
  const auto sil = run_drill("tilt-hex-degrade --sil --quiet", sil_dir);
  const auto hil = run_drill("tilt-hex-degrade --quiet", hil_dir);
  EXPECT_EQ(hil["verdict"], sil["verdict"]) << hil.dump(2);
  const double e_sil = sil["final_position_error_m"], e_hil = hil["final_position_error_m"];
  EXPECT_GT(e_sil, 0.1) << "20 % thrust loss on rotor 1 moves the Tilt-Hex off its point";
  EXPECT_NEAR(e_hil, e_sil, 0.15 * e_sil) << "HIL " << e_hil << " m, SIL " << e_sil << " m";
  bool fault = false;
  for (const auto& e : hil["events"])
    fault |= e["kind"] == "fault" && e.dump().find("rotor_degrade rotor 1") != std::string::npos;
  EXPECT_TRUE(fault) << hil["events"].dump(1);
}

// Real time is meant for real ESCs on can0, so its bus carries only what the DSDL allows:
// GlobalTimeSync (uavcan.protocol 4) at least MIN_BROADCASTING_PERIOD_MS (40 ms) apart,
// previous_transmission_timestamp_usec 0 in the first message and then the time the previous
// one was transmitted, or 0 after a silence (the sandbox stalls the bridge for seconds) or a
// lost echo; the recorded bus (the kernel's stamps of the frames as the bridge's socket saw
// them) gives that time independently. No per-tick lockstep sync; the ESCs keep their own
// clock. (The flight is not the point: the sandbox's one CPU cannot hold real time, and it
// drops frames from full socket buffers, which the bridge counts.)
TEST(Hil, RealTimeBusCarriesTheDsdlsTimeSync) {
  const fs::path dir = fresh_dir("realtime");
  const std::string args = "fly tilt-hex --manoeuvre hover --duration 2 --hil --realtime --quiet --run-dir " + dir.string();
  auto r = hil::test::run_hil(args);
  if (r.exit_code == 2 && r.out.find("--realtime-anyway") != std::string::npos)
    r = hil::test::run_hil(args + " --realtime-anyway");
  ASSERT_TRUE(fs::exists(dir / "run.hlog")) << r.out;
  const auto stats = read_json(dir / "bridge_stats.json");
  const auto d = hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic hil/can_frames --candump --out " +
                                    (dir / "bus.log").string());
  ASSERT_EQ(d.exit_code, 0) << d.out;
  struct Sync {
    long long stamp_us;
    unsigned long long value;
    unsigned tid;
  };
  std::vector<Sync> syncs;
  int lockstep_syncs = 0;
  std::ifstream in(dir / "bus.log");
  std::string line;
  while (std::getline(in, line)) {
    const std::string id = line.substr(line.find(' ') + 7, 8);
    if (id == "0800040A") ++lockstep_syncs;  // priority 8: the lockstep convention
    if (id != "0100040A") continue;          // priority 1, GlobalTimeSync, from node 10
    const std::string data = line.substr(line.find('#') + 1);
    ASSERT_EQ(data.size(), 16u) << line;  // 7 bytes of uint56, the tail byte
    unsigned long long v = 0;
    for (int b = 6; b >= 0; --b) v = v << 8 | std::stoul(data.substr(static_cast<size_t>(2 * b), 2), nullptr, 16);
    const long long us =
        std::stoll(line.substr(1, line.find('.') - 1)) * 1000000 + std::stoll(line.substr(line.find('.') + 1, 6));
    syncs.push_back({us, v, static_cast<unsigned>(std::stoul(data.substr(14, 2), nullptr, 16) & 31u)});
  }
  EXPECT_EQ(lockstep_syncs, 0);
  ASSERT_GE(syncs.size(), 3u) << r.out << stats.dump(1) << hil::test::node_logs(dir);
  EXPECT_EQ(syncs[0].value, 0u);
  int carried = 0;
  for (std::size_t k = 1; k < syncs.size(); ++k) {
    EXPECT_GE(syncs[k].stamp_us - syncs[k - 1].stamp_us, 40'000) << k;
    if (syncs[k].tid != ((syncs[k - 1].tid + 1) & 31u)) continue;  // the one before was not recorded
    if (syncs[k].value != 0) {
      EXPECT_EQ(syncs[k].value, static_cast<unsigned long long>(syncs[k - 1].stamp_us)) << k;
      ++carried;
    }
  }
  EXPECT_GE(carried, 1) << stats.dump(1);
  // The ESCs ran on their own clock (wall seconds), not on the UTC of a sync.
  const auto esc = read_json(dir / "esc1_stats.json");
  EXPECT_LT(esc["sim_time_s"].get<double>(), 1000.0) << esc.dump();
}

// A controller of the user's own over the bus (docs/controller.md): the minimal example
// (built apart, the ctest fixture examples.build_minimal_controller) finds the bridge
// through the run's host-side profile and hovers the fault-free drill in HIL.
TEST(HilDrill, TheMinimalControllerHoversOverTheBus) {
  const fs::path dir = fresh_dir("minimal");
  const auto r = run_drill(std::string(HIL_SOURCE_DIR) + "/examples/minimal_controller/tilt-hex-hover.yaml --hil --quiet --controller " +
                               MINIMAL_CONTROLLER,
                           dir);
  EXPECT_EQ(r["wiring"], "hil");
  EXPECT_EQ(r["exit_reason"], "completed") << r.dump(2);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_LT(r["final_position_error_m"].get<double>(), 0.05);
  EXPECT_EQ(r["controller"]["built_in"], false);
}
