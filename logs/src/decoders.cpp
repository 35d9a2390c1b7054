// CSV decoders of the hil DDS topic types (idl/). To add a type: include its
// PubSubTypes header, write columns_x() and decode_x() like the ones below (fields in IDL
// order, per-rotor sequences as groups of columns), add one line to kDecoders.
// Samples whose sequences exceed the IDL bound (MAX_ROTORS) are malformed: decode fails.
#include "hil/logs/decoders.hpp"

#include <charconv>
#include <string>

#include "CanFramesPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"

namespace hil::logs {

namespace {

using Columns = std::vector<std::string>;

void add_xyz(Columns& c, const std::string& name) {
  for (const char* axis : {"_x", "_y", "_z"}) c.push_back(name + axis);
}

template <typename Array>
void push_all(std::vector<Cell>& cells, const Array& values) {
  for (const auto& v : values) cells.emplace_back(static_cast<double>(v));
}

std::string rotor_prefix(std::size_t i) { return "rotor" + std::to_string(i) + "_"; }

// --- hil::msg::VehicleState ---
Columns columns_vehicle_state(std::size_t) {
  Columns c = {"sim_time_ns", "seq"};
  add_xyz(c, "p_W_m");
  add_xyz(c, "v_W_mps");
  for (const char* q : {"q_WB_w", "q_WB_x", "q_WB_y", "q_WB_z"}) c.push_back(q);
  add_xyz(c, "omega_B_radps");
  return c;
}

bool decode_vehicle_state(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::VehicleStatePubSubType type;  // stateless in deserialize: reuse
  hil::msg::VehicleState m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}};
  push_all(row.cells, m.p_W_m());
  push_all(row.cells, m.v_W_mps());
  push_all(row.cells, m.q_WB());
  push_all(row.cells, m.omega_B_radps());
  return true;
}

// --- hil::msg::RotorCommand ---
Columns columns_rotor_command(std::size_t width) {
  Columns c = {"sim_time_ns", "seq", "controller_mode", "disabled_rotors_mask", "n_rotors"};
  for (std::size_t i = 0; i < width; ++i) c.push_back(rotor_prefix(i) + "omega_cmd_radps");
  return c;
}

bool decode_rotor_command(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::RotorCommandPubSubType type;  // stateless in deserialize: reuse
  hil::msg::RotorCommand m;
  if (!deserialize_sample(type, sample, m) || m.omega_cmd_radps().size() > hil::msg::MAX_ROTORS) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}, static_cast<std::int64_t>(m.controller_mode()),
               std::uint64_t{m.disabled_rotors_mask()}, std::uint64_t{m.omega_cmd_radps().size()}};
  push_all(row.cells, m.omega_cmd_radps());
  row.width = m.omega_cmd_radps().size();
  return true;
}

// --- hil::msg::EscTelemetry ---
Columns columns_esc_telemetry(std::size_t width) {
  Columns c = {"sim_time_ns", "seq", "n_rotors"};
  for (std::size_t i = 0; i < width; ++i) {
    for (const char* field : {"node_id", "omega_radps", "failure_flags", "health", "error_count", "status_age_us", "online",
                              "voltage_V", "current_A", "temperature_K", "power_rating_pct"}) {
      c.push_back(rotor_prefix(i) + field);
    }
  }
  return c;
}

bool decode_esc_telemetry(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::EscTelemetryPubSubType type;  // stateless in deserialize: reuse
  hil::msg::EscTelemetry m;
  if (!deserialize_sample(type, sample, m) || m.rotors().size() > hil::msg::MAX_ROTORS) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}, std::uint64_t{m.rotors().size()}};
  for (const hil::msg::RotorTelemetry& r : m.rotors()) {
    row.cells.insert(row.cells.end(), {std::uint64_t{r.node_id()}, r.omega_radps(), std::uint64_t{r.failure_flags()},
                                       static_cast<std::int64_t>(r.health()), std::uint64_t{r.error_count()},
                                       std::uint64_t{r.status_age_us()}, std::uint64_t{r.online() ? 1u : 0u}, r.voltage_V(),
                                       r.current_A(), r.temperature_K(), std::uint64_t{r.power_rating_pct()}});
  }
  row.width = m.rotors().size();
  return true;
}

// StateMeasurement: what the controller saw.
Columns columns_state_measurement(std::size_t) {
  Columns c = {"sim_time_ns", "seq", "sample_time_ns", "valid"};
  add_xyz(c, "p_W_m");
  add_xyz(c, "v_W_mps");
  for (const char* q : {"q_WB_w", "q_WB_x", "q_WB_y", "q_WB_z"}) c.push_back(q);
  add_xyz(c, "omega_B_radps");
  return c;
}

bool decode_state_measurement(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::StateMeasurementPubSubType type;
  hil::msg::StateMeasurement m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}, std::uint64_t{m.sample_time_ns()},
               std::uint64_t{m.valid() ? 1u : 0u}};
  push_all(row.cells, m.p_W_m());
  push_all(row.cells, m.v_W_mps());
  push_all(row.cells, m.q_WB());
  push_all(row.cells, m.omega_B_radps());
  return true;
}

// ControllerStatus: the controller's view (thesis ch. 5 notation).
Columns columns_controller_status(std::size_t) {
  Columns c = {"sim_time_ns",           "seq",          "measurement_valid", "mode", "law", "failed_rotors_mask",
               "saturated_rotors_mask", "moment_scaled"};
  add_xyz(c, "d_star_B");
  add_xyz(c, "e_p_W_m");
  add_xyz(c, "e_R");
  c.push_back("psi");
  add_xyz(c, "f_r_W_N");
  add_xyz(c, "tau_r_B_Nm");
  add_xyz(c, "spurious_force_W_N");
  return c;
}

bool decode_controller_status(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::ControllerStatusPubSubType type;
  hil::msg::ControllerStatus m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()},
               std::uint64_t{m.seq()},
               std::uint64_t{m.measurement_valid() ? 1u : 0u},
               static_cast<std::int64_t>(m.mode()),
               static_cast<std::int64_t>(m.law()),
               std::uint64_t{m.failed_rotors_mask()},
               std::uint64_t{m.saturated_rotors_mask()},
               std::uint64_t{m.moment_scaled() ? 1u : 0u}};
  push_all(row.cells, m.d_star_B());
  push_all(row.cells, m.e_p_W_m());
  push_all(row.cells, m.e_R());
  row.cells.emplace_back(m.psi());
  push_all(row.cells, m.f_r_W_N());
  push_all(row.cells, m.tau_r_B_Nm());
  push_all(row.cells, m.spurious_force_W_N());
  return true;
}

// --- hil::msg::NodeState ---
Columns columns_node_state(std::size_t) { return {"sim_time_ns", "seq", "node", "state", "detail"}; }

bool decode_node_state(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::NodeStatePubSubType type;
  hil::msg::NodeState m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}, std::string(m.node()),
               static_cast<std::int64_t>(m.state()), std::string(m.detail())};
  return true;
}

// --- hil::msg::RunEvent ---
Columns columns_run_event(std::size_t) { return {"sim_time_ns", "seq", "node", "severity", "kind", "text"}; }

bool decode_run_event(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::RunEventPubSubType type;
  hil::msg::RunEvent m;
  if (!deserialize_sample(type, sample, m)) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()},          std::uint64_t{m.seq()}, std::string(m.node()),
               static_cast<std::int64_t>(m.severity()), std::string(m.kind()),  std::string(m.text())};
  return true;
}

// --- hil::msg::CanFrameBatch --- (frames as frame<i>_ groups; data as hex of its len bytes)
Columns columns_can_frame_batch(std::size_t width) {
  Columns c = {"sim_time_ns", "seq", "frames_not_recorded", "n_frames"};
  for (std::size_t i = 0; i < width; ++i) {
    for (const char* field : {"timestamp_us", "id", "len", "data", "tx", "extended"}) {
      c.push_back("frame" + std::to_string(i) + "_" + field);
    }
  }
  return c;
}

bool decode_can_frame_batch(std::span<const std::uint8_t> sample, DecodedRow& row) {
  thread_local hil::msg::CanFrameBatchPubSubType type;
  hil::msg::CanFrameBatch m;
  if (!deserialize_sample(type, sample, m) || m.frames().size() > 256) return false;
  row.cells = {std::uint64_t{m.sim_time_ns()}, std::uint64_t{m.seq()}, std::uint64_t{m.frames_not_recorded()},
               std::uint64_t{m.frames().size()}};
  static constexpr char kHex[] = "0123456789abcdef";
  for (const hil::msg::CanFrame& f : m.frames()) {
    std::string data;
    for (std::size_t k = 0; k < f.len() && k < f.data().size(); ++k) {
      data += kHex[f.data()[k] >> 4];
      data += kHex[f.data()[k] & 0xF];
    }
    row.cells.insert(row.cells.end(), {std::uint64_t{f.timestamp_us()}, std::uint64_t{f.id()}, std::uint64_t{f.len()}, data,
                                       std::uint64_t{f.tx()}, std::uint64_t{f.extended()}});
  }
  row.width = m.frames().size();
  return true;
}

constexpr Decoder kDecoders[] = {
    {"hil::msg::StateMeasurement", columns_state_measurement, decode_state_measurement},
    {"hil::msg::ControllerStatus", columns_controller_status, decode_controller_status},
    {"hil::msg::VehicleState", columns_vehicle_state, decode_vehicle_state},
    {"hil::msg::RotorCommand", columns_rotor_command, decode_rotor_command},
    {"hil::msg::EscTelemetry", columns_esc_telemetry, decode_esc_telemetry},
    {"hil::msg::NodeState", columns_node_state, decode_node_state},
    {"hil::msg::RunEvent", columns_run_event, decode_run_event},
    {"hil::msg::CanFrameBatch", columns_can_frame_batch, decode_can_frame_batch},
};

}  // namespace

const Decoder* find_decoder(std::string_view type_name) {
  for (const Decoder& d : kDecoders) {
    if (type_name == d.type_name) return &d;
  }
  return nullptr;
}

std::vector<std::string> decoder_type_names() {
  std::vector<std::string> names;
  for (const Decoder& d : kDecoders) names.emplace_back(d.type_name);
  return names;
}

// Shortest text that parses back to the same value (std::to_chars): exact and compact.
template <typename T>
std::string shortest(T value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

std::string format_cell(const Cell& cell) {
  if (const auto* d = std::get_if<double>(&cell)) return shortest(*d);
  if (const auto* f = std::get_if<float>(&cell)) return shortest(*f);
  if (const auto* i = std::get_if<std::int64_t>(&cell)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&cell)) return std::to_string(*u);
  if (const auto* s = std::get_if<std::string>(&cell)) return *s;
  return "";
}

}  // namespace hil::logs
