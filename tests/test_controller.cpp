// A controller of the user's own in the loop (docs/controller.md): started by `--controller`
// or a drill file's `controller:`, graded like ours. The two examples (examples/) are built
// outside the main build by this suite's fixture (tests/build_example.cmake) and flown here.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "drill_util.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-ctl", name); }
using hil::test::read_json;
using hil::test::run_drill;
using hil::test::run_hil;

const std::string kMinimal = MINIMAL_CONTROLLER;  // examples/minimal_controller, as its own build made it
const std::string kExamples = std::string(HIL_SOURCE_DIR) + "/examples";

// The topics whose records a lockstep run repeats bit for bit, whoever started the controller.
const char* const kTopics[] = {"hil/vehicle_state",     "hil/state_measurement", "hil/rotor_command",
                               "hil/esc_telemetry",     "hil/controller_status", "hil/run_event"};

// coreutils' sha256sum of a topic's exported records (as Drill.SilDefaultDrillLogIsByteIdentical...).
std::string sha256(const std::string& text) {
  const fs::path tmp = fs::temp_directory_path() / ("hil-ctl-sha-" + std::to_string(getpid()));
  std::ofstream(tmp) << text;
  FILE* p = popen(("sha256sum < '" + tmp.string() + "'").c_str(), "r");
  char buf[65] = {};
  const size_t got = p != nullptr ? fread(buf, 1, 64, p) : 0;
  if (p != nullptr) pclose(p);
  fs::remove(tmp);
  return std::string(buf, got);
}

}  // namespace

// Ours through `controller:` (found in $PATH) flies the built-in path's log: every topic's
// records equal, and the recorded hashes of the default drill (test_drill.cpp) hold for it.
TEST(Controller, OursAsAForeignControllerRecordsTheBuiltInLogBytes) {
  const std::string bin = fs::path(HIL_BINARY).parent_path().string();
  setenv("PATH", (bin + ":" + std::getenv("PATH")).c_str(), 1);
  const fs::path ours = fresh_dir("builtin"), foreign = fresh_dir("foreign");
  const auto a = run_drill("tilt-hex-rotor1 --sil --quiet", ours);
  const auto b = run_drill(kExamples + "/hil_controller_as_foreign/tilt-hex-rotor1.yaml --sil --quiet", foreign);
  EXPECT_EQ(a["controller"]["built_in"], true);
  EXPECT_EQ(b["controller"]["built_in"], false);
  EXPECT_EQ(b["controller"]["command"], bin + "/hil-controller --run-config {run_config}");
  EXPECT_EQ(b["controller"]["version"], "built from this tree");
  EXPECT_EQ(b["verdict"], "recovered") << b.dump(2);
  for (const char* topic : kTopics) {
    const std::string ra = hil::test::lockstep_records(ours, topic), rb = hil::test::lockstep_records(foreign, topic);
    EXPECT_GT(ra.size(), 500u) << topic;  // the run events: about 1 kB
    EXPECT_TRUE(ra == rb) << topic << " differs";
  }
  // The recorded hashes of Drill.SilDefaultDrillLogIsByteIdenticalToTheRecordedHashes.
  EXPECT_EQ(sha256(hil::test::lockstep_records(foreign, "hil/vehicle_state")),
            "3fbdea35195015115edd9d6b0d1698ea09d7d2eff140dbd070311b6a45e7f5d4");
  EXPECT_EQ(sha256(hil::test::lockstep_records(foreign, "hil/rotor_command")),
            "9ed13ed5c2fbbcc3b795f71d112703783ca454414a0f6d937eb234e3e82309c0");
  // Graded alike: its own status reports the loss at the tick its event does.
  EXPECT_EQ(b["detection_source"], "controller_status");
  EXPECT_EQ(a["detection_latency_s"], b["detection_latency_s"]);
  EXPECT_LE(b["detection_latency_s"].get<double>(), 0.010);
  EXPECT_EQ(a["recovery_time_s"], b["recovery_time_s"]);
}

// The minimal example (a PD hover, fixed allocation) holds the fault-free drill.
TEST(Controller, TheMinimalControllerHoversTheFaultFreeDrill) {
  const fs::path dir = fresh_dir("minimal-hover");
  const auto r = run_drill(kExamples + "/minimal_controller/tilt-hex-hover.yaml --quiet --controller " + kMinimal +
                               " --controller-version 0.1",
                           dir);
  EXPECT_EQ(r["verdict"], "recovered") << r.dump(2);
  EXPECT_LT(r["final_position_error_m"].get<double>(), 0.05);
  EXPECT_LT(r["peak_position_error_m"].get<double>(), 0.1);
  EXPECT_EQ(r["exit_reason"], "completed");
  EXPECT_EQ(r["controller"]["command"], kMinimal);
  EXPECT_EQ(r["controller"]["version"], "0.1");
  EXPECT_EQ(r["detection_source"], "not reported");  // it writes no status and no events
  // Every measurement answered once: the plant's 5000 ticks, each command recorded.
  const auto plant = read_json(dir / "plant_stats.json");
  EXPECT_EQ(plant["stale_commands"], 0);
  EXPECT_EQ(hil::test::lockstep_records(dir, "hil/rotor_command").size() > 0, true);
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(std::ifstream(dir / "controller.log").rdbuf()), {}, '\n'), 2)
      << "ready and ended";
}

// Without fault handling the minimal controller does not recover rotor 1's loss; the report
// says why, and that it never reported a detection (nothing is guessed for it).
TEST(Controller, TheMinimalControllerIsGradedOnTheRotorLoss) {
  const fs::path dir = fresh_dir("minimal-loss");
  const auto r = run_drill("tilt-hex-rotor1 --sil --quiet --controller " + kMinimal, dir);
  const std::string verdict = r["verdict"];
  EXPECT_TRUE(verdict == "lost" || verdict == "degraded") << r.dump(2);
  EXPECT_FALSE(r["verdict_reason"].get<std::string>().empty());
  EXPECT_TRUE(r["detection_latency_s"].is_null());
  EXPECT_EQ(r["detection_source"], "not reported");
  EXPECT_EQ(r["detection"].get<std::string>().rfind("not reported", 0), 0u) << r["detection"];
  EXPECT_TRUE(r["recovery_time_s"].is_null());
  EXPECT_GT(r["peak_position_error_m"].get<double>(), 0.1);
  std::cout << "minimal controller, rotor 1 lost: " << verdict << " (" << r["verdict_reason"].get<std::string>()
            << "), peak error " << r["peak_position_error_m"] << " m\n";
}

// A command that is no executable is refused before anything starts, naming it.
TEST(Controller, ACommandThatCannotStartIsRefusedNamingIt) {
  const fs::path dir = fresh_dir("missing");
  const auto r = run_hil("drill tilt-hex-rotor1 --sil --controller './no-such-controller --fast' --run-dir " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("hil drill: error: --controller: './no-such-controller --fast': "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no-such-controller is no executable file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "config.yaml"));
}

// A controller that exits before the run ends ends it, and the report names its command (a
// drill that ran exits 0 without --expect, whatever its verdict).
TEST(Controller, AControllerThatExitsEndsTheRunNamingIt) {
  const fs::path dir = fresh_dir("exits");
  const auto r = run_drill("tilt-hex-rotor1 --sil --quiet --controller '/bin/sh -c \"exit 4\"'", dir);
  EXPECT_EQ(r["verdict"], "lost");
  EXPECT_EQ(r["exit_reason"], "controller '/bin/sh -c 'exit 4'' exited with status 4") << r.dump(2);
}

// A controller that never shows NODE_READY keeps the run from starting (30 s, the ready
// timeout): the launcher says so, with what the ground station still missed of it.
TEST(Controller, AControllerThatNeverBecomesReadyIsNamed) {
  const fs::path dir = fresh_dir("never-ready");
  const auto r = run_drill("tilt-hex-rotor1 --sil --quiet --controller '/bin/sleep 600'", dir);
  const std::string why = r["exit_reason"];
  EXPECT_EQ(r["verdict"], "lost");
  EXPECT_EQ(why.rfind("the controller '/bin/sleep 600' never became ready within 30 s (", 0), 0u) << why;
  const std::size_t gs = why.find("; ground_station: not ready within 30 s: ");
  EXPECT_NE(gs, std::string::npos) << why;
  EXPECT_NE(why.find("hil/rotor_command: 0 of 1 writers (controller)", gs), std::string::npos) << why;
}

// A controller that writes a topic it does not own (hil/vehicle_state, the plant's) is named
// by the recorder, and the drill is lost for it however well it flew.
TEST(Controller, AnIntruderIsNamedAndTheDrillLost) {
  const fs::path dir = fresh_dir("intruder");
  const std::string ours = fs::path(HIL_BINARY).parent_path().string() + "/hil-controller";
  const auto r = run_drill("tilt-hex-rotor1 --sil --quiet --controller '" + std::string(INTRUDING_CONTROLLER) + " " + ours +
                               " --run-config {run_config}'",
                           dir);
  EXPECT_EQ(r["verdict"], "lost") << r.dump(2);
  const std::string why = r["verdict_reason"];
  EXPECT_EQ(why.rfind("a topic written by a participant that does not own it: ground_station: hil/vehicle_state (owner: plant): "
                      "a writer of participant 'controller'",
                      0),
            0u)
      << why;
  EXPECT_TRUE(hil::test::has_event(r, "intruder")) << r["events"].dump(2);
}

// A campaign flown by the minimal controller says how many of the losses the theory allows
// it recovered: the Tilt-Hex is robust to every single loss (seed 000 Table II), so all six
// are allowed, and the recovered ones are those its rows call recovered.
TEST(Controller, ACampaignComparesTheMinimalControllerWithTheAnalysis) {
  const fs::path dir = fresh_dir("campaign");
  fs::create_directories(dir);
  const fs::path file = dir / "tilt-hex-single.yaml";
  std::ofstream(file) << "name: tilt-hex-single\nairframes: [tilt-hex]\nlosses: single\nseeds: [1]\nwiring: sil\nduration_s: 6\n"
                         "fault_at_s: 1\nparallel: 2\n";
  const auto r = run_hil("campaign " + file.string() + " --controller " + kMinimal + " --run-dir " + (dir / "run").string());
  const auto c = read_json(dir / "run" / "campaign.json");
  ASSERT_EQ(c["rows"].size(), 6u) << r.out;
  int recovered = 0;
  for (const auto& row : c["rows"]) {
    EXPECT_TRUE(row["table_ii_hoverable"].get<bool>()) << row.dump();
    recovered += row["verdict"] == "recovered";
  }
  const auto& cmp = c["comparison"];
  EXPECT_EQ(cmp["allowed"], 6) << cmp.dump();
  EXPECT_EQ(cmp["recovered_where_allowed"], recovered);
  const std::string text = "your controller (" + kMinimal + ") recovered " + std::to_string(recovered) + " of the 6 losses the theory allows";
  EXPECT_EQ(cmp["text"].get<std::string>().rfind(text, 0), 0u) << cmp["text"];
  EXPECT_NE(r.out.find(text), std::string::npos) << r.out;
  EXPECT_EQ(c["controller"]["built_in"], false);
  std::cout << cmp["text"].get<std::string>() << "\n";
}

// With --secure the user's controller authenticates with an identity of its own (`hil
// security issue DIR controller`), as docs/controller.md "DDS Security" tells it to.
TEST(Controller, TheMinimalControllerFliesSecureWithItsOwnIdentity) {
  const fs::path sec = fresh_dir("security"), dir = fresh_dir("secure");
  ASSERT_EQ(run_hil("security init " + sec.string()).exit_code, 0);
  const auto issued = run_hil("security issue " + sec.string() + " controller");
  ASSERT_EQ(issued.exit_code, 0) << issued.out;
  const auto r = run_hil("fly tilt-hex --manoeuvre hover --duration 4 --quiet --secure --security-dir " + sec.string() +
                         " --controller " + kMinimal + " --run-dir " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const auto s = read_json(dir / "summary.json");
  EXPECT_EQ(s["exit_reason"], "completed") << r.out;
  EXPECT_LT(s["final_position_error_m"].get<double>(), 0.05);
  EXPECT_EQ(s["log"]["samples"]["hil/rotor_command"], 2000);  // 4 s at 500 Hz, every tick answered
}
