// CSV export: decoded columns of the generated DDS types match what was written.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "CanFramesPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/csv_export.hpp"
#include "hil/logs/decoders.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using test::TempDir;

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) rows.push_back(split(line));
  return rows;
}

std::string export_csv(const std::string& path, const std::string& topic, ExportFormat format = ExportFormat::kCsv,
                       ExportResult* result = nullptr) {
  const ExportPlan plan = plan_export(path, topic, format);
  std::ostringstream out;
  const ExportResult r = write_export(plan, out);
  if (result != nullptr) *result = r;
  return out.str();
}

hil::msg::VehicleState vehicle_state(std::uint32_t k) {
  hil::msg::VehicleState m;
  m.sim_time_ns(10'000'000ull * k);
  m.seq(k);
  const double x = 0.1 * k;
  m.p_W_m({x, -x / 3.0, 1e-300 * k});
  m.v_W_mps({std::sqrt(2.0) * k, -0.0, 1.0 / 7.0});
  m.q_WB({std::cos(x), 0.0, std::sin(x) * 0.5, std::sin(x) * std::sqrt(0.75)});
  m.omega_B_radps({1e300, -3.14159265358979, static_cast<double>(k)});
  return m;
}

TEST(Export, VehicleStateCsvMatchesTheValuesWritten) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  constexpr std::uint32_t kSamples = 250;
  {
    RunLogWriter w(test::test_config());
    w.open(path, "export");
    hil::msg::VehicleStatePubSubType type;
    const auto id = w.add_topic("vehicle_state", type.getName(), "struct VehicleState {...};");
    const auto other = w.add_topic("other", "hil::msg::Other", "");
    for (std::uint32_t k = 0; k < kSamples; ++k) {
      auto m = vehicle_state(k);
      const auto bytes = serialize_sample(type, m);
      ASSERT_FALSE(bytes.empty());
      ASSERT_TRUE(w.write(id, 5'000 + k, static_cast<std::int64_t>(m.sim_time_ns()), k, bytes));
      ASSERT_TRUE(w.write(other, 0, 0, 0, bytes));  // not exported
    }
    ASSERT_TRUE(w.close());
  }
  ExportResult result;
  const auto rows = parse_csv(export_csv(path, "vehicle_state", ExportFormat::kCsv, &result));
  EXPECT_EQ(result.rows, kSamples);
  EXPECT_EQ(result.undecodable_samples, 0u);
  ASSERT_EQ(rows.size(), kSamples + 1);
  const std::vector<std::string> header = {"recv_time_ns",    "source_time_ns",  "record_seq",     "sim_time_ns", "seq",
                                           "p_W_m_x",         "p_W_m_y",         "p_W_m_z",        "v_W_mps_x",   "v_W_mps_y",
                                           "v_W_mps_z",       "q_WB_w",          "q_WB_x",         "q_WB_y",      "q_WB_z",
                                           "omega_B_radps_x", "omega_B_radps_y", "omega_B_radps_z"};
  EXPECT_EQ(rows[0], header);
  for (std::uint32_t k = 0; k < kSamples; ++k) {
    const auto& row = rows[k + 1];
    const auto m = vehicle_state(k);
    ASSERT_EQ(row.size(), header.size());
    EXPECT_EQ(row[0], std::to_string(5'000 + k));
    EXPECT_EQ(row[1], std::to_string(m.sim_time_ns()));
    EXPECT_EQ(row[2], std::to_string(k));
    EXPECT_EQ(row[3], std::to_string(m.sim_time_ns()));
    EXPECT_EQ(row[4], std::to_string(m.seq()));
    std::vector<double> expected;
    for (double v : m.p_W_m()) expected.push_back(v);
    for (double v : m.v_W_mps()) expected.push_back(v);
    for (double v : m.q_WB()) expected.push_back(v);
    for (double v : m.omega_B_radps()) expected.push_back(v);
    for (std::size_t c = 0; c < expected.size(); ++c) {
      const double parsed = std::strtod(row[5 + c].c_str(), nullptr);
      EXPECT_EQ(parsed, expected[c]) << "sample " << k << " column " << header[5 + c];  // bit-exact
      EXPECT_EQ(std::signbit(parsed), std::signbit(expected[c]));
    }
  }
}

TEST(Export, SequencesGetColumnsForTheWidestSample) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "");
    hil::msg::RotorCommandPubSubType command_type;
    hil::msg::EscTelemetryPubSubType esc_type;
    const auto cmd = w.add_topic("rotor_command", command_type.getName(), "");
    const auto esc = w.add_topic("esc_telemetry", esc_type.getName(), "");
    for (std::uint32_t k = 0; k < 2; ++k) {
      hil::msg::RotorCommand c;
      c.sim_time_ns(k);
      c.seq(k);
      c.controller_mode(k == 0 ? hil::msg::CONTROLLER_MODE_NOMINAL : hil::msg::CONTROLLER_MODE_FAILSAFE);
      c.disabled_rotors_mask(k == 0 ? 0u : 0b1001u);
      c.omega_cmd_radps().assign(k == 0 ? 4 : 6, 500.5 + k);
      ASSERT_TRUE(w.write(cmd, 0, k, k, serialize_sample(command_type, c)));
    }
    hil::msg::EscTelemetry t;
    t.seq(9);
    hil::msg::RotorTelemetry r;
    r.node_id(21);
    r.omega_radps(612.25);
    r.failure_flags(0x80000001u);
    r.health(hil::msg::HEALTH_CRITICAL);
    r.online(true);
    r.voltage_V(14.8f);
    r.current_A(std::nanf(""));
    r.temperature_K(300.5f);
    r.power_rating_pct(42);
    t.rotors().assign(2, r);
    ASSERT_TRUE(w.write(esc, 0, 0, 9, serialize_sample(esc_type, t)));
    ASSERT_TRUE(w.close());
  }
  const auto cmd_rows = parse_csv(export_csv(path, "rotor_command"));
  ASSERT_EQ(cmd_rows.size(), 3u);
  ASSERT_EQ(cmd_rows[0].size(), 3u + 5u + 6u);
  EXPECT_EQ(cmd_rows[0].back(), "rotor5_omega_cmd_radps");
  ASSERT_EQ(cmd_rows[1].size(), cmd_rows[0].size());  // padded
  EXPECT_EQ(cmd_rows[1][5], "1");                     // CONTROLLER_MODE_NOMINAL
  EXPECT_EQ(cmd_rows[1][7], "4");                     // n_rotors
  EXPECT_EQ(cmd_rows[1][8], "500.5");
  EXPECT_EQ(cmd_rows[1][12], "");
  EXPECT_EQ(cmd_rows[2][6], "9");
  EXPECT_EQ(cmd_rows[2][13], "501.5");

  const auto esc_rows = parse_csv(export_csv(path, "esc_telemetry"));
  ASSERT_EQ(esc_rows.size(), 2u);
  ASSERT_EQ(esc_rows[0].size(), 3u + 3u + 2u * 11u);
  const auto& h = esc_rows[0];
  const auto& v = esc_rows[1];
  auto col = [&](const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return v[static_cast<std::size_t>(it - h.begin())];
  };
  EXPECT_EQ(col("n_rotors"), "2");
  EXPECT_EQ(col("rotor1_node_id"), "21");
  EXPECT_EQ(col("rotor1_omega_radps"), "612.25");
  EXPECT_EQ(col("rotor1_failure_flags"), "2147483649");
  EXPECT_EQ(col("rotor1_health"), "3");
  EXPECT_EQ(col("rotor1_online"), "1");
  EXPECT_EQ(std::strtof(col("rotor1_voltage_V").c_str(), nullptr), 14.8f);
  EXPECT_EQ(col("rotor0_current_A"), "nan");
  EXPECT_EQ(col("rotor0_power_rating_pct"), "42");
}

TEST(Export, RawHexWorksForAnyTypeAndBadSamplesAreCounted) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  const std::vector<std::uint8_t> odd = {0x00, 0x01, 0xAB, 0xFF};
  {
    RunLogWriter w(test::test_config());
    w.open(path, "");
    const auto mystery = w.add_topic("mystery", "vendor::Mystery", "");
    const auto state = w.add_topic("state", "hil::msg::VehicleState", "");
    ASSERT_TRUE(w.write(mystery, 7, 8, 9, odd));
    ASSERT_TRUE(w.write(state, 1, 2, 3, odd));  // far too short for a VehicleState
    ASSERT_TRUE(w.close());
  }
  EXPECT_EQ(export_csv(path, "mystery", ExportFormat::kRawHex),
            "recv_time_ns,source_time_ns,record_seq,payload_hex\n7,8,9,0001abff\n");
  ExportResult result;
  const std::string csv = export_csv(path, "state", ExportFormat::kCsv, &result);
  EXPECT_EQ(result.rows, 0u);
  EXPECT_EQ(result.undecodable_samples, 1u);
  EXPECT_EQ(parse_csv(csv).size(), 1u);  // just the header

  try {
    plan_export(path, "mystery", ExportFormat::kCsv);
    ADD_FAILURE() << "no error for a type without decoder";
  } catch (const LogError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no CSV decoder for type 'vendor::Mystery' of topic 'mystery'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("hil::msg::VehicleState"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--raw"), std::string::npos) << msg;
  }
  try {
    plan_export(path, "nope", ExportFormat::kRawHex);
    ADD_FAILURE() << "no error for an unknown topic";
  } catch (const LogError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("run log '" + path + "' has no topic 'nope' (topics: mystery, state)"), std::string::npos) << msg;
  }
}

TEST(Decoders, CanFrameBatchDecodesEveryFrameField) {
  hil::msg::CanFrameBatchPubSubType type;
  hil::msg::CanFrameBatch m;
  m.sim_time_ns(2'000'000);
  m.seq(4);
  m.frames_not_recorded(1);
  hil::msg::CanFrame f;
  f.timestamp_us(1765812345000001ull);
  f.id(0x1234);
  f.len(2);
  f.data({0xAB, 0x01, 0, 0, 0, 0, 0, 0});
  f.tx(true);
  m.frames({f});
  const Decoder* d = find_decoder(type.getName());
  ASSERT_NE(d, nullptr);
  DecodedRow row;
  ASSERT_TRUE(d->decode(serialize_sample(type, m), row));
  ASSERT_EQ(row.width, 1u);
  const std::vector<std::string> columns = d->columns(row.width);
  const std::vector<std::string> expect_columns = {
      "sim_time_ns", "seq",        "frames_not_recorded", "n_frames",  "frame0_timestamp_us",
      "frame0_id",   "frame0_len", "frame0_data",         "frame0_tx", "frame0_extended"};
  EXPECT_EQ(columns, expect_columns);
  std::vector<std::string> values;
  for (const Cell& c : row.cells) values.push_back(format_cell(c));
  const std::vector<std::string> expect_values = {"2000000", "4", "1", "1", "1765812345000001", "4660", "2", "ab01", "1", "0"};
  EXPECT_EQ(values, expect_values);
}

TEST(Decoders, RegistryCoversTheIdlTypesAndSurvivesGarbage) {
  for (const char* type :
       {"hil::msg::VehicleState", "hil::msg::RotorCommand", "hil::msg::EscTelemetry", "hil::msg::StateMeasurement",
        "hil::msg::ControllerStatus", "hil::msg::NodeState", "hil::msg::RunEvent", "hil::msg::CanFrameBatch"}) {
    const Decoder* d = find_decoder(type);
    ASSERT_NE(d, nullptr) << type;
    EXPECT_FALSE(d->columns(3).empty());
    // Random bytes must decode to false or to something, never crash or throw.
    std::vector<std::uint8_t> bytes(300);
    std::uint32_t x = 1;
    for (int trial = 0; trial < 200; ++trial) {
      bytes.resize(static_cast<std::size_t>(trial) * 3 % 300);
      for (auto& b : bytes) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
      DecodedRow row;
      (void)d->decode(bytes, row);
    }
  }
  EXPECT_EQ(find_decoder("hil::msg::Nope"), nullptr);
  EXPECT_EQ(decoder_type_names().size(), 8u);
}

}  // namespace
}  // namespace hil::logs
