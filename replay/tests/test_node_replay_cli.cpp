// `hil replay RUN --node ...` end to end: the SIL default drill flown by the real processes
// over DDS, then its controller and plant replayed from the run's log alone. The expected
// figures (how many commands, the first tick a gain acts on) are read from the log here with
// RunLogReader, independently of the replay's code.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "StateMeasurementPubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return hil::test::fresh_dir("hil-node-replay-cli", name); }

struct LogFacts {
  std::size_t rotor_commands = 0;
  long first_valid_measurement_seq = -1;
};

LogFacts read_facts(const fs::path& log_path) {
  LogFacts f;
  hil::logs::RunLogReader reader;
  reader.open(log_path.string());
  std::map<std::uint16_t, std::string> topic_of;
  hil::msg::StateMeasurementPubSubType type;
  hil::logs::Record r;
  while (reader.next(r)) {
    if (const auto* s = std::get_if<hil::logs::SchemaRecord>(&r.body)) topic_of[s->topic_id] = s->topic_name;
    const auto* d = std::get_if<hil::logs::DataRecord>(&r.body);
    if (d == nullptr) continue;
    if (topic_of[d->topic_id] == "hil/rotor_command") ++f.rotor_commands;
    hil::msg::StateMeasurement m;
    if (topic_of[d->topic_id] == "hil/state_measurement" && hil::logs::deserialize_sample(type, d->payload, m) && m.valid() &&
        (f.first_valid_measurement_seq < 0 || m.seq() < f.first_valid_measurement_seq))
      f.first_valid_measurement_seq = m.seq();
  }
  return f;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(NodeReplayCli, TheDrillsControllerAndPlantReplayIdenticallyAndAGainChangeIsAWhatIf) {
  const fs::path run = fresh_dir("drill");
  const auto drill = hil::test::run_hil("drill tilt-hex-rotor1 --sil --quiet --run-dir " + run.string());
  ASSERT_EQ(drill.exit_code, 0) << drill.out << hil::test::node_logs(run);
  const LogFacts facts = read_facts(run / "run.hlog");
  ASSERT_EQ(facts.rotor_commands, 10000u);  // 20 s at 500 Hz
  ASSERT_GT(facts.first_valid_measurement_seq, 0);

  // The same build and configuration: bit for bit. The lone log is enough (its attachments).
  const fs::path same = fresh_dir("same");
  const auto t0 = std::chrono::steady_clock::now();
  const auto ctl = hil::test::run_hil("replay " + (run / "run.hlog").string() + " --node controller --run-dir " + same.string());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(ctl.exit_code, 0) << ctl.out;
  EXPECT_NE(ctl.out.find("identical: " + std::to_string(facts.rotor_commands) + " rotor commands"), std::string::npos) << ctl.out;
  std::cout << "node replay of the 20 s drill's controller: " << wall_s << " s wall\n";
  EXPECT_TRUE(read_json(same / "node_replay.json")["identical"].get<bool>());

  const auto plant = hil::test::run_hil("replay " + run.string() + " --node plant --run-dir " + fresh_dir("plant").string());
  EXPECT_EQ(plant.exit_code, 0) << plant.out;
  EXPECT_NE(plant.out.find("identical: 10001 vehicle states"), std::string::npos) << plant.out;

  // A what-if: a larger position gain. Exit 0 (the divergence is the answer), the table, and
  // the first divergence at the first valid measurement (before it the hover input is held).
  const fs::path what_if = fresh_dir("k_p");
  const auto changed = hil::test::run_hil("replay " + run.string() +
                                          " --node controller --set airframe.controller.k_p=6 --run-dir " + what_if.string());
  EXPECT_EQ(changed.exit_code, 0) << changed.out;
  EXPECT_NE(changed.out.find("divergence over time"), std::string::npos) << changed.out;
  EXPECT_NE(changed.out.find("first divergence: seq " + std::to_string(facts.first_valid_measurement_seq) + ","),
            std::string::npos)
      << changed.out;
  const nlohmann::json j = read_json(what_if / "node_replay.json");
  EXPECT_FALSE(j["identical"].get<bool>());
  const nlohmann::json& cmd = j["streams"][0];
  EXPECT_EQ(cmd["topic"], "hil/rotor_command");
  EXPECT_EQ(cmd["first_divergence"]["seq"].get<long>(), facts.first_valid_measurement_seq);
  double max_dw = 0.0;
  for (const auto& v : cmd["max_abs"]) max_dw = std::max(max_dw, v.get<double>());
  EXPECT_GT(max_dw, 0.0);
  EXPECT_EQ(cmd["bin_max_abs"].size(), 20u);  // one row per second of the 20 s run
  std::ifstream html(what_if / "node_replay.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_NE(changed.out.find((what_if / "node_replay.html").string()), std::string::npos) << "the report's path is printed";

  // An unknown key is refused before anything runs (status 2, the key named).
  const auto bad = hil::test::run_hil("replay " + run.string() + " --node controller --set airframe.controller.k_q=6 --run-dir " +
                                      fresh_dir("bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("k_q"), std::string::npos) << bad.out;
}
