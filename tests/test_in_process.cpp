// The in-process lane (`--in-process`) against the DDS lane of processes, the reference: the
// same configuration gives the same recorded samples, byte for byte, on every topic the
// comparison of `hil replay --rerun` compares; and what it cannot carry out is refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "drill_util.hpp"
#include "hil/logs/decoders.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/replay/log_compare.hpp"
#include "test_util.hpp"

namespace hil::test {
namespace {

namespace fs = std::filesystem;

struct Sample {
  std::int64_t source_time_ns = 0;
  std::uint32_t seq = 0;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Sample&) const = default;
};

// The writer of a run event (its "node" field): the writers' events interleave in the order
// they reached the recorder, so each writer is a stream of its own.
std::string event_writer(std::span<const std::uint8_t> payload) {
  const logs::Decoder* d = logs::find_decoder("hil::msg::RunEvent");
  logs::DecodedRow row;
  if (d == nullptr || !d->decode(payload, row)) return "?";
  const std::vector<std::string> columns = d->columns(row.width);
  for (std::size_t c = 0; c < columns.size() && c < row.cells.size(); ++c) {
    if (columns[c] == "node") return logs::format_cell(row.cells[c]);
  }
  return "?";
}

// Every DATA record of a run log, per topic in file order, read with the log library. Left
// out, as `hil replay --rerun` leaves them out: the lifecycle states (which of them the
// recorder gets depends on DDS discovery) and a sample recorded twice in a row (the plant's
// re-sent measurement when an answer is 100 ms of wall time late).
std::map<std::string, std::vector<Sample>> samples_of(const fs::path& log) {
  logs::RunLogReader reader;
  reader.open(log.string());
  std::map<std::uint16_t, std::string> names;
  std::map<std::string, std::vector<Sample>> out;
  logs::Record r;
  while (reader.next(r)) {
    if (const auto* s = std::get_if<logs::SchemaRecord>(&r.body)) names[s->topic_id] = s->topic_name;
    const auto* d = std::get_if<logs::DataRecord>(&r.body);
    if (d == nullptr) continue;
    std::string topic = names.count(d->topic_id) ? names[d->topic_id] : "?";
    if (topic == "hil/node_state") continue;
    if (topic == "hil/run_event") topic += "[" + event_writer(d->payload) + "]";
    Sample s{d->source_time_ns, d->seq, {d->payload.begin(), d->payload.end()}};
    std::vector<Sample>& v = out[topic];
    if (!v.empty() && v.back() == s) continue;
    v.push_back(std::move(s));
  }
  return out;
}

// "" when both logs hold the same samples; else the first difference.
std::string difference(const fs::path& dds_log, const fs::path& in_process_log) {
  const auto a = samples_of(dds_log), b = samples_of(in_process_log);
  for (const auto& [topic, samples] : a) {
    if (!b.count(topic)) return topic + ": only in the DDS run";
  }
  for (const auto& [topic, samples] : b) {
    const auto it = a.find(topic);
    if (it == a.end()) return topic + ": only in the in-process run";
    const std::vector<Sample>& ref = it->second;
    for (std::size_t k = 0; k < std::min(ref.size(), samples.size()); ++k) {
      if (!(ref[k] == samples[k]))
        return topic + ": sample " + std::to_string(k) + " (seq " + std::to_string(ref[k].seq) + ", t = " +
               std::to_string(ref[k].source_time_ns) + " ns) differs";
    }
    if (ref.size() != samples.size())
      return topic + ": " + std::to_string(ref.size()) + " samples over DDS, " + std::to_string(samples.size()) + " in process";
  }
  return "";
}

// The same `hil ARGS` once over DDS and once --in-process, both completed, in DIR/dds and
// DIR/in-process; then their logs compared (with the test's own reading and with the
// comparison of `hil replay --rerun`). `duration_s`: the run's, for the expected samples.
void expect_same_samples(const std::string& args, const fs::path& dir, double duration_s) {
  const Result dds = run_hil(args + " --run-dir " + (dir / "dds").string());
  ASSERT_EQ(dds.exit_code, 0) << dds.out;
  const Result mem = run_hil(args + " --in-process --run-dir " + (dir / "in-process").string());
  ASSERT_EQ(mem.exit_code, 0) << mem.out;
  ASSERT_NE(mem.out.find("in process"), std::string::npos) << mem.out;
  for (const char* f : {"summary.json", "config.yaml", "plant_stats.json", "controller_stats.json", "ground_station_stats.json"})
    EXPECT_TRUE(fs::exists(dir / "in-process" / f)) << f;

  const auto samples = samples_of(dir / "in-process" / "run.hlog");
  // The plant's truth every 2 ms tick and its final state at t = duration (500 Hz control).
  ASSERT_TRUE(samples.count("hil/vehicle_state"));
  EXPECT_EQ(samples.at("hil/vehicle_state").size(), static_cast<std::size_t>(duration_s * 500 + 1.5));
  EXPECT_EQ(samples.at("hil/rotor_command").size(), static_cast<std::size_t>(duration_s * 500 + 0.5));
  for (const char* t : {"hil/state_measurement", "hil/esc_telemetry", "hil/controller_status", "hil/run_event[plant]"})
    EXPECT_TRUE(samples.count(t)) << t;
  EXPECT_EQ(difference(dir / "dds" / "run.hlog", dir / "in-process" / "run.hlog"), "");
  const replay::LogComparison c =
      replay::compare_run_logs((dir / "dds" / "run.hlog").string(), (dir / "in-process" / "run.hlog").string());
  EXPECT_FALSE(c.first.has_value()) << replay::divergence_text(*c.first);
  EXPECT_GT(c.samples_compared, static_cast<std::uint64_t>(duration_s * 500 * 4));
}

TEST(InProcess, TheDefaultDrillRecordsTheSamplesOfTheDdsRun) {
  ScratchDir dir("in-process-default");
  expect_same_samples("drill tilt-hex-rotor1 --sil --quiet", dir.path(), 20);
  const nlohmann::json dds = read_json(dir.path() / "dds" / "report.json");
  const nlohmann::json mem = read_json(dir.path() / "in-process" / "report.json");
  EXPECT_EQ(mem["verdict"], "recovered");
  EXPECT_EQ(mem["verdict"], dds["verdict"]);
  EXPECT_TRUE(fs::exists(dir.path() / "in-process" / "report.html"));
}

TEST(InProcess, ADegradeDrillRecordsTheSamplesOfTheDdsRun) {
  ScratchDir dir("in-process-degrade");
  expect_same_samples("drill tilt-hex-degrade --sil --quiet", dir.path(), 6);
}

TEST(InProcess, ASensorFaultDrillRecordsTheSamplesOfTheDdsRun) {
  ScratchDir dir("in-process-sensor");
  expect_same_samples("drill tilt-hex-sensor --quiet", dir.path(), 10);
}

TEST(InProcess, ALongHoverRecordsTheSamplesOfTheDdsRun) {
  ScratchDir dir("in-process-hover");
  expect_same_samples("fly tilt-hex --manoeuvre hover --duration 30 --quiet", dir.path(), 30);
}

// The comparison sees a difference where there is one: another seed's noise.
TEST(InProcess, TheComparisonFindsAnotherSeedsRun) {
  ScratchDir dir("in-process-seed");
  const std::string args = "fly tilt-hex --manoeuvre hover --duration 2 --quiet --in-process";
  ASSERT_EQ(run_hil(args + " --seed 1 --run-dir " + (dir.path() / "s1").string()).exit_code, 0);
  ASSERT_EQ(run_hil(args + " --seed 2 --run-dir " + (dir.path() / "s2").string()).exit_code, 0);
  ASSERT_EQ(run_hil(args + " --seed 1 --run-dir " + (dir.path() / "s1b").string()).exit_code, 0);
  EXPECT_NE(difference(dir.path() / "s1" / "run.hlog", dir.path() / "s2" / "run.hlog"), "");
  EXPECT_EQ(difference(dir.path() / "s1" / "run.hlog", dir.path() / "s1b" / "run.hlog"), "");
}

// A drill the lane cannot carry out is refused before anything runs, naming what and saying
// to drop --in-process.
TEST(InProcess, WhatNeedsProcessesOrTheBusIsRefused) {
  ScratchDir dir("in-process-refused");
  const struct {
    std::string args, names;
  } cases[] = {
      {"drill tilt-hex-controller-kill --in-process", "process_kill fault of controller"},
      {"drill tilt-hex-can-loss --in-process", "can_loss fault"},
      {"drill tilt-hex-rotor1 --in-process", "HIL wiring"},
      {"fly tilt-hex --manoeuvre hover --realtime --in-process", "real-time run"},
      {"drill tilt-hex-rotor1 --sil --in-process --controller /bin/true", "a controller of your own"},
  };
  for (const auto& c : cases) {
    const fs::path run = dir.path() / "run";
    const Result r = run_hil(c.args + " --run-dir " + run.string());
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.names), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find("drop --in-process"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(run / "run.hlog")) << c.args;
  }
}

// The campaign in process gives seed 000 Table II's answer, as over DDS (test_drill's
// Campaign.ShippedHexarotorsAgreeWithTheAnalysisOnEverySingleLoss), and splits its wall time.
TEST(InProcess, TheShippedHexarotorsCampaignAgreesWithTheAnalysis) {
  ScratchDir dir("in-process-campaign");
  const Result r = run_hil("campaign " + std::string(HIL_SOURCE_DIR) +
                           "/campaigns/hexarotors-single.yaml --in-process --run-dir " + (dir.path() / "c").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json c = read_json(dir.path() / "c" / "campaign.json");
  ASSERT_EQ(c["rows"].size(), 36u) << r.out;
  for (const auto& row : c["rows"]) {
    const bool vulnerable = row["airframe"] == "star-hex" || row["airframe"] == "alpha-hex";
    EXPECT_EQ(row["table_ii_hoverable"].get<bool>(), !vulnerable) << row.dump();
    EXPECT_TRUE(row["agrees"].get<bool>()) << row.dump();
  }
  const nlohmann::json& split = c["speed"]["wall_split"];
  for (const char* k : {"startup_s", "flight_s", "report_s", "plan_and_analyses_s"}) EXPECT_GT(split.value(k, -1.0), 0.0) << k;
  EXPECT_NE(r.out.find("start-up"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir.path() / "c" / "campaign.html"));
}

// An atlas over beta: its members are written as airframe files with the swept value, and
// the prediction follows seed 000 Table II (beta = 0 with alpha = 35 deg is fully vulnerable:
// no single loss hovers; beta = +-10 deg is robust); campaign.html plots it against beta.
TEST(InProcess, AnAtlasSweepsTheGeneratorParameter) {
  ScratchDir dir("in-process-atlas");
  const fs::path file = dir.path() / "atlas.yaml";
  std::ofstream(file) << "name: atlas-test\nairframes: [tilt-hex]\nlosses: single\nseeds: [1]\nwiring: sil\nduration_s: 3\n"
                         "fault_at_s: 1\nparallel: 2\n";
  const fs::path run = dir.path() / "a";
  const Result r = run_hil("campaign " + file.string() + " --family hexarotor --sweep beta=-10:10:10 --in-process --run-dir " +
                           run.string());
  const nlohmann::json c = read_json(run / "campaign.json");
  ASSERT_EQ(c["rows"].size(), 18u) << r.out;
  for (const char* member : {"tilt-hex-beta-10", "tilt-hex-beta0", "tilt-hex-beta10"})
    EXPECT_TRUE(fs::exists(run / "airframes" / (std::string(member) + ".yaml"))) << member;
  for (const auto& row : c["rows"]) {
    const bool beta0 = row["airframe"] == "tilt-hex-beta0";
    EXPECT_EQ(row["table_ii_hoverable"].get<bool>(), !beta0) << row.dump();
  }
  std::ifstream html(run / "campaign.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("beta [deg]"), std::string::npos);
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_NE(page.find("tilt-hex-beta0: 0 of 6 recovered, 0 predicted (limit-aware), 0 (Def. 6)"), std::string::npos) << page;
}

}  // namespace
}  // namespace hil::test
