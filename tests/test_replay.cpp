// `hil replay RUN --rerun` as a user runs it: a recorded run flown again from what its log
// carries, compared record by record with the recording (docs/replay.md "Re-run").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "hil/logs/run_log_reader.hpp"
#include "scratch_dir.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-replay", name); }

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (l == line) return true;
  }
  return false;
}

// A short SIL drill (8 s, rotor 1 fails at 3 s): the shipped default drill shortened.
fs::path short_drill_file() {
  const fs::path file = hil::test::scratch_dir("hil-replay") / "short-rotor1.yaml";
  std::ofstream(file) << "name: short-rotor1\n"
                         "airframe: tilt-hex\n"
                         "wiring: sil\n"
                         "time_mode: lockstep\n"
                         "duration_s: 8\n"
                         "seed: 3\n"
                         "start_W_m: [0, 0, 1]\n"
                         "faults:\n"
                         "  - {at_s: 3, kind: rotor_fail, rotors: [1]}\n";
  return file;
}

// The drill, flown once per test process (the re-run tests share it).
const fs::path& recorded_drill() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("drill");
    const auto r = hil::test::run_hil("drill " + short_drill_file().string() + " --quiet --run-dir " + d.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return d;
  }();
  return dir;
}

}  // namespace

TEST(Rerun, ASilDrillReRunsIdentically) {
  const fs::path& run = recorded_drill();
  const fs::path again = fresh_dir("drill-again");
  const auto r = hil::test::run_hil("replay " + run.string() + " --rerun --quiet --run-dir " + again.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << hil::test::node_logs(again);
  EXPECT_TRUE(has_line(r.out, "identical")) << r.out;
  EXPECT_TRUE(has_line(r.out, again.string())) << r.out;
  // The re-run is a run directory of its own, from the documents the log carried.
  EXPECT_EQ(hil::test::read_text(again / "drill.yaml"), hil::test::read_text(run / "drill.yaml"));
  EXPECT_EQ(hil::test::read_text(again / "airframe.yaml"), hil::test::read_text(std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml"));
  EXPECT_TRUE(fs::exists(again / "report.json"));
  const auto info = hil::test::run_hil("log info " + (again / "run.hlog").string());
  EXPECT_NE(info.out.find("attachments: 4"), std::string::npos) << info.out;
}

TEST(Rerun, AGainWhatIfDivergesAndShowsBothReports) {
  const fs::path& run = recorded_drill();
  const fs::path whatif = fresh_dir("drill-whatif");
  const auto r = hil::test::run_hil("replay " + run.string() + " --rerun --quiet --set airframe.controller.k_p=8 --run-dir " +
                                    whatif.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << hil::test::node_logs(whatif);
  // The gain changes the controller's commands: some sample differs (the table shows how much).
  const std::regex divergence(
      R"(diverged: hil/[a-z_]+ at t = [0-9.]+ s \(seq [0-9]+, sample [0-9]+\): [a-zA-Z0-9_]+ \S+ \(recorded\) vs \S+ \(re-run\))");
  EXPECT_TRUE(std::regex_search(r.out, divergence)) << r.out;
  EXPECT_NE(r.out.find("drill short-rotor1:"), std::string::npos) << r.out;
  for (const char* row : {"verdict", "detection latency", "peak position error", "recovery time", "recorded", "re-run"}) {
    EXPECT_NE(r.out.find(row), std::string::npos) << row << "\n" << r.out;
  }
  EXPECT_NE(hil::test::read_text(whatif / "airframe.yaml").find("k_p: 8"), std::string::npos) << hil::test::read_text(whatif / "airframe.yaml");
}

TEST(Rerun, ALoneCopiedLogReRuns) {
  const fs::path lone = fresh_dir("lone");
  fs::create_directories(lone);
  fs::copy_file(recorded_drill() / "run.hlog", lone / "flight.hlog");
  const fs::path again = fresh_dir("lone-again");
  const auto r = hil::test::run_hil("replay " + (lone / "flight.hlog").string() + " --rerun --quiet --run-dir " + again.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << hil::test::node_logs(again);
  EXPECT_TRUE(has_line(r.out, "identical")) << r.out;
}

TEST(Rerun, BadSetsAreRefusedNamingKeyAndValue) {
  const fs::path& run = recorded_drill();
  auto r = hil::test::run_hil("replay " + run.string() + " --rerun --set config.seed=-1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--set config.seed=-1: the changed config.yaml does not load"), std::string::npos) << r.out;
  r = hil::test::run_hil("replay " + run.string() + " --rerun --set airframe.controler.k_p=3");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--set airframe.controler.k_p=3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("controler"), std::string::npos) << r.out;
}

TEST(Rerun, ALogWithoutAttachmentsSaysWhatItLacks) {
  const fs::path dir = fresh_dir("bare");
  fs::create_directories(dir);
  {
    hil::logs::RunLogWriter w;
    w.open((dir / "run.hlog").string(), "no attachments");
    const auto id = w.add_topic("hil/vehicle_state", "hil::msg::VehicleState", "");
    const std::vector<std::uint8_t> sample = {0, 1, 0, 0};
    w.write(id, 0, 0, 0, sample);
    w.close();
  }
  const auto r = hil::test::run_hil("replay " + dir.string() + " --rerun");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("run.hlog: log without the run configuration (config.yaml) and the airframe (airframe.yaml): it "
                       "plays, but cannot be re-run"),
            std::string::npos)
      << r.out;
}

// A log whose samples are not what its configuration flies: the samples of a seed-2 flight
// under the attachments of a seed-1 flight. The re-run flies seed 1 and must say where the
// recording differs, with exit status 1.
TEST(Rerun, ARecordingItsConfigurationDoesNotReproduceIsADivergence) {
  const fs::path a = fresh_dir("seed1");
  const fs::path b = fresh_dir("seed2");
  ASSERT_EQ(hil::test::run_hil("fly tilt-hex --manoeuvre hover --duration 1 --quiet --seed 1 --run-dir " + a.string()).exit_code,
            0);
  ASSERT_EQ(hil::test::run_hil("fly tilt-hex --manoeuvre hover --duration 1 --quiet --seed 2 --run-dir " + b.string()).exit_code,
            0);
  const fs::path mixed = fresh_dir("mixed");
  fs::create_directories(mixed);
  {
    hil::logs::RunLogWriter w;
    w.open((mixed / "run.hlog").string(), "seed 2 samples, seed 1 documents");
    hil::logs::RunLogReader from_a, from_b;
    from_a.open((a / "run.hlog").string());
    from_b.open((b / "run.hlog").string());
    hil::logs::Record rec;
    while (from_a.next(rec)) {
      if (const auto* att = std::get_if<hil::logs::AttachmentRecord>(&rec.body)) w.attach(att->name, att->content);
    }
    std::map<std::uint16_t, std::uint16_t> ids;
    while (from_b.next(rec)) {
      if (const auto* s = std::get_if<hil::logs::SchemaRecord>(&rec.body)) {
        ids[s->topic_id] = w.add_topic(s->topic_name, s->type_name, s->definition);
      } else if (const auto* d = std::get_if<hil::logs::DataRecord>(&rec.body)) {
        w.write(ids.at(d->topic_id), d->recv_time_ns, d->source_time_ns, d->seq, d->payload);
      }
    }
    w.close();
  }
  const fs::path again = fresh_dir("mixed-again");
  const auto r = hil::test::run_hil("replay " + mixed.string() + " --rerun --quiet --run-dir " + again.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  // The seed drives sensor and motor noise: the recording differs within the first 0.1 s.
  const std::regex early(
      R"(diverged: hil/(state_measurement|esc_telemetry|vehicle_state|rotor_command|controller_status) at t = 0\.0[0-9]+ s)");
  EXPECT_TRUE(std::regex_search(r.out, early)) << r.out;
}

TEST(Rerun, ARealTimeRunIsRefusedWithTheReason) {
  const fs::path rt = fresh_dir("realtime");
  // 0, or 3 when this machine did not hold real time: either way the run has its log.
  const auto fly = hil::test::run_hil("fly tilt-hex --manoeuvre hover --duration 1 --realtime --quiet --run-dir " + rt.string());
  ASSERT_TRUE(fly.exit_code == 0 || fly.exit_code == 3) << fly.out;
  const auto r = hil::test::run_hil("replay " + rt.string() + " --rerun");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("a real-time run cannot be re-run bit for bit"), std::string::npos) << r.out;
}
