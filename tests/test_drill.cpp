// Fault drills as a user runs them: `hil drill` and `hil campaign` with real processes over
// DDS (SIL wiring here; the HIL drills are in test_hil.cpp), checked against the seeds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drill_util.hpp"

namespace fs = std::filesystem;

namespace {
// Removed when the test process ends, pass or fail (test_util.hpp).
fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-drill", name); }

using hil::test::has_event;
using hil::test::read_json;
using hil::test::run_drill;
}  // namespace

// Lockstep is our promise: the SIL default drill's vehicle_state and rotor_command records
// (source time, seq and CDR payload, without the receive time) hash to the values recorded
// before the node layer moved to the node framework (issue 12). A change that alters them on
// purpose updates the hashes and says so in its commit.
namespace {
std::string records_sha256(const fs::path& dir, const std::string& topic) {
  const fs::path out = dir / (fs::path(topic).filename().string() + ".csv");
  const auto x =
      hil::test::run_hil("log export " + (dir / "run.hlog").string() + " --topic " + topic + " --raw --out " + out.string());
  EXPECT_EQ(x.exit_code, 0) << x.out;
  // coreutils' sha256sum: an independent hash of the exported rows.
  const std::string cmd = "tail -n +2 '" + out.string() + "' | cut -d, -f2- | sha256sum";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[65] = {};
  const size_t got = p != nullptr ? fread(buf, 1, 64, p) : 0;
  if (p != nullptr) pclose(p);
  return std::string(buf, got);
}
}  // namespace

TEST(Drill, SilDefaultDrillLogIsByteIdenticalToTheRecordedHashes) {
  const fs::path dir = fresh_dir("hash");
  const auto r = run_drill("tilt-hex-rotor1 --sil --quiet", dir);
  EXPECT_EQ(r["verdict"], "recovered");
  EXPECT_EQ(records_sha256(dir, "hil/vehicle_state"), "3fbdea35195015115edd9d6b0d1698ea09d7d2eff140dbd070311b6a45e7f5d4");
  EXPECT_EQ(records_sha256(dir, "hil/rotor_command"), "9ed13ed5c2fbbcc3b795f71d112703783ca454414a0f6d937eb234e3e82309c0");
}

TEST(Drill, DefaultDrillRecoversOnTheRemainingRotors) {
  const fs::path dir = fresh_dir("default");
  const auto r = run_drill("--sil --expect recovered", dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  // Failure flag polled every 10 ms (seed 000 Sec. VI-A).
  EXPECT_LE(r["detection_latency_s"].get<double>(), 0.010);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.3);
  EXPECT_LT(r["recovery_time_s"].get<double>(), 4.0);  // Fig. 9: settled within about 4 s
  EXPECT_EQ(r["energy_J_per_motor"].size(), 6u);
  EXPECT_TRUE(r.contains("can_vehicle_bus_load_per_sim_s"));  // null in SIL
  // Rotor 1 and the opposite rotor 4 are off; the others carry the vehicle.
  EXPECT_LT(r["final_rotor_speeds_radps"][0].get<double>(), 1.0);
  EXPECT_LT(r["final_rotor_speeds_radps"][3].get<double>(), 1.0);
  EXPECT_GT(r["final_rotor_speeds_radps"][1].get<double>(), 300.0);
  EXPECT_TRUE(has_event(r, "switched_to_failed"));
  std::ifstream html(dir / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_GE(static_cast<int>(std::count(page.begin(), page.end(), '\n')), 10);
  EXPECT_NE(page.find("<svg"), std::string::npos);
  for (const char* fetch : {"<script", "<link", "src=", "url("})
    EXPECT_EQ(page.find(fetch), std::string::npos) << fetch;  // offline
}

TEST(Drill, YHexRotorLossPeaksAndConvergesAsSeed000SecVII) {
  const auto r = run_drill("y-hex-rotor1", fresh_dir("yhex"));
  // Paper: peak |e_p| = 0.46 m about 1.1 s after the failure, then convergence. Our gains are
  // not the paper's (it does not give them): same shape, smaller peak (see docs/drills.md).
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_GT(r["peak_position_error_m"].get<double>(), 0.1);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.6);
  EXPECT_GT(r["peak_after_fault_s"].get<double>(), 0.5);
  EXPECT_LT(r["peak_after_fault_s"].get<double>(), 1.5);
  // Rotors 4 and 6 slow down, 2, 3 and 5 take over (Fig. 12).
  const auto& w = r["final_rotor_speeds_radps"];
  EXPECT_LT(w[3].get<double>(), w[1].get<double>());
  EXPECT_LT(w[5].get<double>(), w[2].get<double>());
}

TEST(Drill, StarAndAlphaHexLoseStaticHoverOnARotorLoss) {
  for (const std::string a : {"star-hex", "alpha-hex"}) {
    const auto r = run_drill(a + "-rotor1 --expect lost", fresh_dir(a));
    EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
    EXPECT_TRUE(r["static_hover_lost"].get<bool>());
    EXPECT_TRUE(has_event(r, "no_static_hover")) << a;
  }
}

TEST(Drill, RestoredRotorRestartsAndTheHealthyControllerTakesOver) {
  const auto r = run_drill("tilt-hex-restart", fresh_dir("restart"));
  EXPECT_TRUE(has_event(r, "restarting"));
  EXPECT_TRUE(has_event(r, "switched_to_healthy"));
  EXPECT_LT(r["final_position_error_m"].get<double>(), 0.05);
  EXPECT_LT(std::abs(r["final_rpy_deg"][0].get<double>()), 1.0);  // level again
  EXPECT_GT(r["final_rotor_speeds_radps"][0].get<double>(), 300.0);
}

TEST(Drill, ControllerKilledFor200msKeepsTheTiltHexAirborne) {
  const fs::path dir = fresh_dir("controller-kill");
  const auto r = run_drill("tilt-hex-controller-kill", dir, 0, /*real_time=*/true);
  EXPECT_NE(r["verdict"], "lost") << r.dump(2);
  EXPECT_FALSE(r["on_ground"].get<bool>());
  bool restarted = false;
  for (const auto& e : r["executed_by_runner"]) restarted |= e["what"] == "restart controller";
  EXPECT_TRUE(restarted) << r["executed_by_runner"].dump();
}

TEST(Drill, KilledGroundStationRestartsAndNothingAfterTheGapIsLost) {
  const fs::path dir = fresh_dir("gs-kill");
  const auto r = run_drill("tilt-hex-ground-station-kill", dir, 0, /*real_time=*/true);
  // (Once in about 20 runs here the plant was killed by SIGABRT, or the restarted recorder got
  // no ESC telemetry: the node logs say which, next time.)
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2) << hil::test::node_logs(dir);
  // The log reads to the end of the run: the last state is at t = 6 s, recorded after the gap.
  EXPECT_NEAR(r["sim_s"].get<double>(), 6.0, 1e-6);
  const auto ev = hil::test::run_hil("log events " + (dir / "run.hlog").string());
  EXPECT_NE(ev.out.find("end"), std::string::npos) << ev.out;
}

TEST(Drill, BadDrillFilesAreRefusedWithFileLineAndField) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  auto r = hil::test::run_hil("drill " +
                              write("a.yaml", "airframe: tilt-hex\nfaults:\n  - {at_s: 1, kind: rotor_explode, rotors: [1]}\n"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("a.yaml:3: field 'faults[0].kind': unknown fault kind 'rotor_explode'"), std::string::npos) << r.out;
  r = hil::test::run_hil("drill " +
                         write("b.yaml", "airframe: tilt-hex\nfaults:\n  - {at_s: 1, kind: rotor_fail, rotors: [7]}\n"));
  EXPECT_NE(r.out.find("rotor 7 does not exist (the airframe has rotors 1 to 6)"), std::string::npos) << r.out;
  r = hil::test::run_hil("drill " +
                         write("c.yaml", "airframe: tilt-hex\nwiring: sil\nfaults:\n  - {at_s: 1, kind: can_loss, rate: 0.1}\n"));
  EXPECT_NE(r.out.find("needs the CAN bus: set wiring: hil"), std::string::npos) << r.out;
  r = hil::test::run_hil("drill " +
                         write("e.yaml", "airframe: tilt-hex\nwiring: sil\nfaults:\n  - {at_s: 1, kind: esc_restart, rotors: [1]}\n"));
  EXPECT_NE(r.out.find("e.yaml:4: field 'faults[0].kind': esc_restart needs the CAN bus: set wiring: hil"), std::string::npos)
      << r.out;
  r = hil::test::run_hil("drill tilt-hex-esc-restart --sil");
  EXPECT_NE(r.out.find("--sil: the drill's esc_restart fault needs the CAN bus (HIL)"), std::string::npos) << r.out;
  r = hil::test::run_hil(
      "drill " + write("d.yaml", "airframe: tilt-hex\nduration_s: 5\nfaults:\n  - {at_s: 9, kind: rotor_fail, rotors: [1]}\n"));
  EXPECT_NE(r.out.find("is not within the drill's 5 s"), std::string::npos) << r.out;
  r = hil::test::run_hil("drill no-such-drill");
  EXPECT_NE(r.out.find("no drill named 'no-such-drill' (shipped: "), std::string::npos) << r.out;
}

// Issue 13: one pair loss of each kind of campaigns/hexarotors-pairs.yaml (SIL, both rotors
// fail at 2 s, hover at 1 m). Expectations from the four-rotor closed forms (core
// Authority tests): tilt-hex without the adjacent 1 and 6 hovers inside the limits (about
// 1.15 rad/s^2 left); beta-hex without 4 and 5 hovers by Def. 6 only with rotors 1 and 2 below
// w_min (it descends instead of climbing away on rotors pinned at their limits); tilt-hex
// without 1 and 2 has no static hover (Def. 6). About 5 s each.
TEST(Drill, PairLossesAgreeWithTheLimitAwarePrediction) {
  const fs::path dir = fresh_dir("pairs");
  fs::create_directories(dir);
  auto drill = [&](const std::string& airframe, const std::string& rotors) {
    const fs::path file = dir / (airframe + "-" + rotors.substr(0, 1) + rotors.substr(rotors.size() - 1) + ".yaml");
    std::ofstream(file) << "airframe: " << airframe << "\nwiring: sil\ntime_mode: lockstep\nduration_s: 8\nseed: 1\n"
                        << "start_W_m: [0, 0, 1]\nfaults:\n  - {at_s: 2, kind: rotor_fail, rotors: [" << rotors << "]}\n";
    return file.string();
  };
  auto r = run_drill(drill("tilt-hex", "1, 6") + " --expect recovered", dir / "tilt-hex-16");
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_FALSE(has_event(r, "no_static_hover"));
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.4);
  EXPECT_GT(r["final_rotor_speeds_radps"][1].get<double>(), 500.0);  // rotors 2 and 5 near 89 % of the maximum
  EXPECT_LT(r["final_rotor_speeds_radps"][2].get<double>(), 160.0);  // rotors 3 and 4 near 16 %
  r = run_drill(drill("beta-hex", "4, 5") + " --expect lost", dir / "beta-hex-45");
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  EXPECT_TRUE(has_event(r, "no_static_hover"));
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 1.5);  // descends, does not climb away
  r = run_drill(drill("tilt-hex", "1, 2") + " --expect lost", dir / "tilt-hex-12");
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  EXPECT_TRUE(has_event(r, "no_static_hover"));
}

// The same recoverable and outside-limits pairs with the failed controller on the
// limit-respecting allocation (failsafe: {allocation: limits}, core/limit_allocator.hpp;
// campaigns/hexarotors-pairs-limits.yaml): it recovers what the limit-aware prediction calls
// recoverable and, like the thesis' mapper, cannot hover where the unique four-rotor hover
// input is below w_min.
TEST(Drill, PairLossesWithTheLimitsAllocationAgreeWithTheLimitAwarePrediction) {
  const fs::path dir = fresh_dir("pairs-limits");
  fs::create_directories(dir);
  auto drill = [&](const std::string& airframe, const std::string& rotors) {
    const fs::path file = dir / (airframe + "-" + rotors.substr(0, 1) + rotors.substr(rotors.size() - 1) + ".yaml");
    std::ofstream(file) << "airframe: " << HIL_SOURCE_DIR << "/campaigns/airframes/" << airframe
                        << "-limits.yaml\nwiring: sil\ntime_mode: lockstep\nduration_s: 8\nseed: 1\n"
                        << "start_W_m: [0, 0, 1]\nfaults:\n  - {at_s: 2, kind: rotor_fail, rotors: [" << rotors << "]}\n";
    return file.string();
  };
  auto r = run_drill(drill("tilt-hex", "1, 6") + " --expect recovered", dir / "tilt-hex-16");
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_FALSE(has_event(r, "no_static_hover"));
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.4);
  r = run_drill(drill("beta-hex", "4, 5") + " --expect lost", dir / "beta-hex-45");
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  EXPECT_TRUE(has_event(r, "no_static_hover"));
}

// Seed 000 Table II in closed loop: every single loss of every shipped hexarotor, verdict vs
// the analysis. beta-hex and fast-hex fly their own attitude gains (see their airframe files:
// the yaw authority left on four rotors, and the angular-rate noise floor). 36 lockstep drills
// of 12 s: 2 min 46 s of wall time at the file's 2 at a time (2 min 4 s one at a time) on 2 cores
// with another job on one of them; lockstep, so the verdicts do not depend on the load.
TEST(Campaign, ShippedHexarotorsAgreeWithTheAnalysisOnEverySingleLoss) {
  const fs::path dir = fresh_dir("campaign");
  const auto r = hil::test::run_hil("campaign " + std::string(HIL_SOURCE_DIR) + "/campaigns/hexarotors-single.yaml --run-dir " +
                                    dir.string());
  const auto c = read_json(dir / "campaign.json");
  ASSERT_EQ(c["rows"].size(), 36u) << r.out;
  for (const auto& row : c["rows"]) {
    // Seed 000 Table II: star-hex and alpha-hex are fully vulnerable, the others robust.
    const bool vulnerable = row["airframe"] == "star-hex" || row["airframe"] == "alpha-hex";
    EXPECT_EQ(row["table_ii_hoverable"].get<bool>(), !vulnerable) << row.dump();
    EXPECT_TRUE(row["agrees"].get<bool>()) << row.dump();
  }
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // --keep-logs disagreeing (the default): a drill's run log stays exactly when it disagrees
  // with a prediction (or was lost); every drill keeps its report.
  std::size_t logs = 0;
  for (const auto& drill : fs::directory_iterator(dir)) {
    if (!fs::exists(drill.path() / "config.yaml")) continue;
    EXPECT_TRUE(fs::exists(drill.path() / "report.json")) << drill.path();
    logs += fs::exists(drill.path() / "run.hlog") ? 1 : 0;
  }
  std::size_t disagreeing = 0;
  for (const auto& row : c["rows"]) disagreeing += row["agrees"].get<bool>() && row["agrees_limit_aware"].get<bool>() ? 0 : 1;
  EXPECT_EQ(logs, disagreeing) << r.out;
  EXPECT_NE(r.out.find("run logs kept: " + std::to_string(disagreeing) + " of 36 drills"), std::string::npos) << r.out;
}

// Campaigns beyond one machine go through an existing job runner (issue 16): `--list` prints
// one self-contained `hil drill` command a drill, GNU parallel runs them (from another working
// directory), and `merge` builds the table `hil campaign` builds when it runs the drills
// itself (SIL lockstep drills repeat bit for bit). A drill without its report is named.
TEST(Campaign, ListedDrillsRunByGnuParallelMergeToTheCampaignsOwnTable) {
  const fs::path dir = fresh_dir("campaign-list");
  fs::create_directories(dir);
  const fs::path file = dir / "small.yaml";
  std::ofstream(file) << "name: small\nairframes: [tilt-hex]\nlosses: single\nseeds: [1]\nwiring: sil\nduration_s: 5\n"
                         "fault_at_s: 1\nparallel: 2\n";
  const fs::path listed = dir / "listed";
  const auto list = hil::test::run_hil("campaign " + file.string() + " --list --run-dir " + listed.string());
  ASSERT_EQ(list.exit_code, 0) << list.out;
  EXPECT_TRUE(fs::exists(listed / "campaign.yaml"));
  std::ofstream commands(dir / "commands.txt");
  int n = 0;
  std::istringstream lines(list.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(" drill '") == std::string::npos) continue;
    commands << line << "\n";
    ++n;
  }
  commands.close();
  EXPECT_EQ(n, 6) << list.out;
  const std::string parallel = "cd / && parallel --will-cite -j 2 < '" + (dir / "commands.txt").string() + "' > '" +
                               (dir / "parallel.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(parallel.c_str()), 0) << "GNU parallel (Debian package parallel): see " << dir / "parallel.log";
  const auto merged = hil::test::run_hil("campaign merge " + listed.string());
  const fs::path own = dir / "own";
  const auto direct = hil::test::run_hil("campaign " + file.string() + " --run-dir " + own.string());
  EXPECT_EQ(merged.exit_code, direct.exit_code) << merged.out << direct.out;
  auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(text(listed / "campaign.csv"), text(own / "campaign.csv"));
  // The printed table too (the header and a row a drill).
  auto table = [](const std::string& out) {
    std::string rows;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("airframe ", 0) == 0 || line.rfind("tilt-hex ", 0) == 0) rows += line + "\n";
    }
    return rows;
  };
  const std::string merged_table = table(merged.out);
  EXPECT_EQ(std::count(merged_table.begin(), merged_table.end(), '\n'), 7) << merged.out;
  EXPECT_EQ(merged_table, table(direct.out));
  fs::remove(listed / "tilt-hex-r3-s1" / "report.json");
  const auto incomplete = hil::test::run_hil("campaign merge " + listed.string());
  EXPECT_EQ(incomplete.exit_code, 2);
  EXPECT_NE(incomplete.out.find("1 of 6 drills have no readable <drill>/report.json in the directories given: tilt-hex-r3-s1"),
            std::string::npos)
      << incomplete.out;
}
