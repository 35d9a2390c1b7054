// `hil log` as the CLI runs it: parsing, output, exit codes and error messages.
#include <gtest/gtest.h>

#include <sstream>

#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "log_command.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using cli::add_log_command;
using cli::LogOptions;
using cli::run_log;
using test::TempDir;

struct CliRun {
  int status = -1;
  std::string out;
  std::string err;
};

CliRun run_cli(std::vector<std::string> args) {
  CLI::App app{"test", "hil"};
  LogOptions options;
  add_log_command(app, options);
  std::vector<const char*> argv = {"hil"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());  // throws CLI::ParseError
  std::ostringstream out, err;
  CliRun run;
  run.status = run_log(options, out, err);
  run.out = out.str();
  run.err = err.str();
  return run;
}

void write_demo_log(const std::string& path, bool close) {
  RunLogWriter w(test::test_config());
  w.open(path, "tilt-hex rotor-loss drill");
  hil::msg::VehicleStatePubSubType type;
  const auto id = w.add_topic("vehicle_state", type.getName(), "struct VehicleState {...};");
  for (std::uint32_t k = 0; k < 101; ++k) {
    hil::msg::VehicleState m;
    m.sim_time_ns(10'000'000ull * k);
    m.seq(k);
    m.p_W_m({0.0, 0.0, 0.01 * k});
    w.write(id, 1'000'000 + k, static_cast<std::int64_t>(m.sim_time_ns()), k, serialize_sample(type, m));
  }
  for (int e = 0; e < 3; ++e) {
    w.write_event(0, 500'000'000LL * e, Severity::kWarning, "ground_station", "controller silent for 1.0 s");
  }
  w.flush();
  if (close) w.close();
  // else: the destructor closes... so copy first (see the callers)
}

TEST(LogCommand, InfoPrintsTheSummary) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  write_demo_log(path, true);
  const CliRun run = run_cli({"log", "info", path, "--events", "2"});
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("label: \"tilt-hex rotor-loss drill\""), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("clean close: yes (index present and consistent)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("vehicle_state"), std::string::npos);
  EXPECT_NE(run.out.find("hil::msg::VehicleState"), std::string::npos);
  EXPECT_NE(run.out.find("time span: source 0.000 .. 1.000 s (1.000 s), 101 samples, 3 events"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("100.0"), std::string::npos);  // mean Hz
  EXPECT_NE(run.out.find("events: 3 (first 2 listed)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("controller silent for 1.0 s"), std::string::npos);
  EXPECT_NE(run.out.find("damaged regions: none"), std::string::npos);
}

TEST(LogCommand, InfoOnAKilledAndDamagedLog) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  write_demo_log(path, true);
  auto bytes = test::read_bytes(path);
  bytes.resize(bytes.size() - 200);  // no index any more, last record cut
  bytes[bytes.size() / 2] ^= 0xFF;
  test::write_bytes(path, bytes);
  const CliRun run = run_cli({"log", "info", path});
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("clean close: no"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("damaged regions: 2"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("record CRC mismatch"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("record cut off by the end of the file"), std::string::npos) << run.out;
}

TEST(LogCommand, EventsAndExport) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  write_demo_log(path, true);
  const CliRun events = run_cli({"log", "events", path});
  EXPECT_EQ(events.status, 0);
  EXPECT_NE(events.out.find("3 events\n"), std::string::npos) << events.out;
  const CliRun two = run_cli({"log", "events", path, "--max", "2"});
  EXPECT_NE(two.out.find("3 events (2 listed)"), std::string::npos) << two.out;
  // info's default stays 20 although the events subcommand has its own default
  const CliRun info = run_cli({"log", "info", path});
  EXPECT_NE(info.out.find("events: 3\n"), std::string::npos) << info.out;

  const CliRun to_stdout = run_cli({"log", "export", path, "--topic", "vehicle_state"});
  EXPECT_EQ(to_stdout.status, 0) << to_stdout.err;
  EXPECT_EQ(to_stdout.out.rfind("recv_time_ns,source_time_ns,record_seq,sim_time_ns,seq,p_W_m_x", 0), 0u);
  EXPECT_NE(to_stdout.out.find("\n1000100,1000000000,100,1000000000,100,0,0,1,0,0,0,0,0,0,0,0,0,0\n"), std::string::npos)
      << to_stdout.out.substr(to_stdout.out.size() - 200);

  const std::string csv = dir.file("state.csv");
  const CliRun to_file = run_cli({"log", "export", path, "--topic", "vehicle_state", "--csv", "--out", csv});
  EXPECT_EQ(to_file.status, 0) << to_file.err;
  const auto file_bytes = test::read_bytes(csv);
  EXPECT_EQ(std::string(file_bytes.begin(), file_bytes.end()), to_stdout.out);
  EXPECT_NE(to_file.err.find("101 rows"), std::string::npos) << to_file.err;

  const CliRun raw = run_cli({"log", "export", path, "--topic", "vehicle_state", "--raw"});
  EXPECT_EQ(raw.status, 0);
  EXPECT_NE(raw.out.find("payload_hex\n1000000,0,0,0001"), std::string::npos) << raw.out.substr(0, 200);
}

TEST(LogCommand, ErrorsExitWithStatus2AndNameTheFileOrTopic) {
  TempDir dir;
  const std::string missing = dir.file("missing.hillog");
  CliRun run = run_cli({"log", "info", missing});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find(missing), std::string::npos) << run.err;

  const std::string text = dir.file("notes.txt");
  test::write_bytes(text, std::vector<std::uint8_t>(40, 'x'));
  run = run_cli({"log", "events", text});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("'" + text + "' is not a run log (bad magic bytes)"), std::string::npos) << run.err;

  const std::string path = dir.file("run.hillog");
  write_demo_log(path, true);
  const std::string out_path = dir.file("never.csv");
  run = run_cli({"log", "export", path, "--topic", "rotor_command", "--out", out_path});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("has no topic 'rotor_command' (topics: vehicle_state)"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(out_path));  // checked before any output

  run = run_cli({"log", "export", path, "--topic", "vehicle_state", "--out", dir.file("no/dir/x.csv")});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("no/dir/x.csv"), std::string::npos);

  EXPECT_THROW(run_cli({"log", "export", path, "--topic", "vehicle_state", "--csv", "--raw"}), CLI::ParseError);
  EXPECT_THROW(run_cli({"log", "export", path}), CLI::ParseError);  // --topic required
  EXPECT_THROW(run_cli({"log"}), CLI::ParseError);                  // a subcommand is required
}

// Issue 11: before the plant starts, the controller, the bridge and the ground station each
// repeat their "ready" every 100 ms, interleaved, all at simulated time 0. The listings show
// each once with its count; the log keeps every record, and events at other times or with
// other text are never folded.
TEST(LogCommand, RepeatedReadyEventsAreListedOnceWithTheirCount) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "hil drill");
    for (int k = 0; k < 20; ++k) {
      w.write_event(100 * k, 0, Severity::kInfo, "controller", "ready: controller matched the plant");
      if (k < 12)
        w.write_event(100 * k + 1, 0, Severity::kInfo, "can_bridge", "ready: can bridge matched and every ESC answered");
      if (k < 3) w.write_event(100 * k + 2, 0, Severity::kInfo, "ground_station", "ready: ground station matched every writer");
    }
    w.write_event(5000, 0, Severity::kInfo, "plant", "start: lockstep");
    w.write_event(6000, 5'000'000'000LL, Severity::kWarning, "controller", "loss_detected: rotor 1");
    w.write_event(7000, 6'000'000'000LL, Severity::kWarning, "controller", "loss_detected: rotor 1");
    w.close();
  }
  auto count = [](const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
  };
  const CliRun events = run_cli({"log", "events", path});
  EXPECT_EQ(events.status, 0) << events.err;
  EXPECT_EQ(count(events.out, "controller matched the plant"), 1u) << events.out;
  EXPECT_NE(events.out.find("controller matched the plant (x20)\n"), std::string::npos) << events.out;
  EXPECT_NE(events.out.find("every ESC answered (x12)\n"), std::string::npos) << events.out;
  EXPECT_NE(events.out.find("matched every writer (x3)\n"), std::string::npos) << events.out;
  EXPECT_NE(events.out.find("start: lockstep\n"), std::string::npos) << events.out;
  EXPECT_EQ(count(events.out, "loss_detected: rotor 1\n"), 2u) << events.out;  // 5 s and 6 s
  // 38 records, 6 lines: 32 repeats folded.
  EXPECT_NE(events.out.find("38 events, 32 repeats folded\n"), std::string::npos) << events.out;
  // The order of first occurrences is kept.
  EXPECT_LT(events.out.find("controller matched"), events.out.find("can bridge matched"));
  EXPECT_LT(events.out.find("ground station matched"), events.out.find("start: lockstep"));
  const CliRun two = run_cli({"log", "events", path, "--max", "2"});
  EXPECT_NE(two.out.find("38 events, 32 repeats folded (2 listed)"), std::string::npos) << two.out;

  const CliRun info = run_cli({"log", "info", path, "--events", "4"});
  EXPECT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("events: 38, 32 repeats folded (first 4 listed)\n"), std::string::npos) << info.out;
  EXPECT_EQ(count(info.out, "controller matched the plant (x20)"), 1u) << info.out;
  EXPECT_NE(info.out.find("start: lockstep"), std::string::npos) << info.out;  // the 4th line
}

}  // namespace
}  // namespace hil::logs
