// The fields of the hil topic types (idl/), one table per type: name (as in the IDL), unit
// and how to read it from a message. The CSV export (decoders.cpp), the log comparison of a
// re-run (which compares the CSV columns), node replay's comparison (replay/) and the live
// view (view/) all read a message through these tables, so a field is named once.
//
// A table lists the fixed fields in IDL order (the sequence left out), then, for a type with a
// per-rotor (or per-frame) sequence, the sequence and the fields of one element (logs/tests/
// test_fields.cpp checks them against idl/). Each reader names the numbers its own way:
// the CSV as p_W_m_x / q_WB_w / rotor0_omega_radps, node replay as p_W_m[0] / rotors[0].online.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "CanFrames.h"
#include "ControllerStatus.h"
#include "EscTelemetry.h"
#include "NodeState.h"
#include "RotorCommand.h"
#include "RunEvent.h"
#include "StateMeasurement.h"
#include "VehicleState.h"
#include "hil/logs/decoders.hpp"

namespace hil::logs::fields {

// How a field's values are named: one value, a vector (x, y, z), a quaternion (w, x, y, z).
enum class Shape { kScalar, kXyz, kWxyz };

inline std::size_t size_of(Shape s) { return s == Shape::kScalar ? 1 : s == Shape::kXyz ? 3 : 4; }

// One field of `Msg`: its values appended to `out` typed as the message has them (an integer
// stays an integer, a float a float: the CSV prints each exactly).
template <class Msg>
struct Field {
  const char* name;
  const char* unit;  // SI; "" for counts, flags, modes and identifiers; times carry theirs in the name
  Shape shape;
  void (*get)(const Msg&, std::vector<Cell>& out);
};

template <class Array>
void put_doubles(std::vector<Cell>& out, const Array& a) {
  for (const auto& v : a) out.emplace_back(static_cast<double>(v));
}

inline Cell flag(bool b) { return std::uint64_t{b ? 1u : 0u}; }

// The element of a type without a sequence.
struct NoItem {};

template <class Msg>
struct Table;  // Table<Msg>: type_name, fields; with a sequence also Item, items(), item_fields, ...

template <>
struct Table<msg::VehicleState> {
  using Msg = msg::VehicleState;
  using Item = NoItem;
  static constexpr const char* type_name = "hil::msg::VehicleState";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"p_W_m", "m", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.p_W_m()); }},
      {"v_W_mps", "m/s", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.v_W_mps()); }},
      {"q_WB", "", Shape::kWxyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.q_WB()); }},
      {"omega_B_radps", "rad/s", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.omega_B_radps()); }},
  };
};

// What the controller saw (a delayed, noisy VehicleState).
template <>
struct Table<msg::StateMeasurement> {
  using Msg = msg::StateMeasurement;
  using Item = NoItem;
  static constexpr const char* type_name = "hil::msg::StateMeasurement";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"sample_time_ns", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sample_time_ns()}); }},
      {"valid", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(flag(m.valid())); }},
      {"p_W_m", "m", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.p_W_m()); }},
      {"v_W_mps", "m/s", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.v_W_mps()); }},
      {"q_WB", "", Shape::kWxyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.q_WB()); }},
      {"omega_B_radps", "rad/s", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.omega_B_radps()); }},
  };
};

// The controller's view (thesis ch. 5 notation).
template <>
struct Table<msg::ControllerStatus> {
  using Msg = msg::ControllerStatus;
  using Item = NoItem;
  static constexpr const char* type_name = "hil::msg::ControllerStatus";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"measurement_valid", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(flag(m.measurement_valid())); }},
      {"mode", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(m.mode())); }},
      {"law", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(m.law())); }},
      {"failed_rotors_mask", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.failed_rotors_mask()}); }},
      {"saturated_rotors_mask", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.saturated_rotors_mask()}); }},
      {"moment_scaled", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(flag(m.moment_scaled())); }},
      {"d_star_B", "", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.d_star_B()); }},
      {"e_p_W_m", "m", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.e_p_W_m()); }},
      {"e_R", "", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.e_R()); }},
      {"psi", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(m.psi()); }},
      {"f_r_W_N", "N", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.f_r_W_N()); }},
      {"tau_r_B_Nm", "N m", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.tau_r_B_Nm()); }},
      {"spurious_force_W_N", "N", Shape::kXyz, [](const Msg& m, std::vector<Cell>& o) { put_doubles(o, m.spurious_force_W_N()); }},
  };
};

template <>
struct Table<msg::RotorCommand> {
  using Msg = msg::RotorCommand;
  using Item = double;
  static constexpr const char* type_name = "hil::msg::RotorCommand";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"controller_mode", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(m.controller_mode())); }},
      {"disabled_rotors_mask", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.disabled_rotors_mask()}); }},
  };
  // The per-rotor sequence: its IDL name, what one element is, its bound, the element's fields
  // (name "": the element itself).
  static constexpr const char* items_name = "omega_cmd_radps";
  static constexpr const char* item_noun = "rotor";
  static constexpr std::size_t max_items = msg::MAX_ROTORS;
  static const std::vector<double>& items(const Msg& m) { return m.omega_cmd_radps(); }
  static constexpr Field<Item> item_fields[] = {
      {"", "rad/s", Shape::kScalar, [](const double& w, std::vector<Cell>& o) { o.emplace_back(w); }},
  };
};

template <>
struct Table<msg::EscTelemetry> {
  using Msg = msg::EscTelemetry;
  using Item = msg::RotorTelemetry;
  static constexpr const char* type_name = "hil::msg::EscTelemetry";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
  };
  static constexpr const char* items_name = "rotors";
  static constexpr const char* item_noun = "rotor";
  static constexpr std::size_t max_items = msg::MAX_ROTORS;
  static const std::vector<Item>& items(const Msg& m) { return m.rotors(); }
  static constexpr Field<Item> item_fields[] = {
      {"node_id", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{r.node_id()}); }},
      {"omega_radps", "rad/s", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(r.omega_radps()); }},
      {"failure_flags", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{r.failure_flags()}); }},
      {"health", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(r.health())); }},
      {"error_count", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{r.error_count()}); }},
      {"status_age_us", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{r.status_age_us()}); }},
      {"online", "", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(flag(r.online())); }},
      {"voltage_V", "V", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(r.voltage_V()); }},
      {"current_A", "A", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(r.current_A()); }},
      {"temperature_K", "K", Shape::kScalar, [](const Item& r, std::vector<Cell>& o) { o.emplace_back(r.temperature_K()); }},
      {"power_rating_pct", "%", Shape::kScalar,
       [](const Item& r, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{r.power_rating_pct()}); }},
  };
};

template <>
struct Table<msg::NodeState> {
  using Msg = msg::NodeState;
  using Item = NoItem;
  static constexpr const char* type_name = "hil::msg::NodeState";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"node", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::string(m.node())); }},
      {"state", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(m.state())); }},
      {"detail", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::string(m.detail())); }},
  };
};

template <>
struct Table<msg::RunEvent> {
  using Msg = msg::RunEvent;
  using Item = NoItem;
  static constexpr const char* type_name = "hil::msg::RunEvent";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"node", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::string(m.node())); }},
      {"severity", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(static_cast<std::int64_t>(m.severity())); }},
      {"kind", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::string(m.kind())); }},
      {"text", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::string(m.text())); }},
  };
};

// Raw CAN frames of a HIL run; a frame's data as hex of its len bytes.
template <>
struct Table<msg::CanFrameBatch> {
  using Msg = msg::CanFrameBatch;
  using Item = msg::CanFrame;
  static constexpr const char* type_name = "hil::msg::CanFrameBatch";
  static constexpr Field<Msg> fields[] = {
      {"sim_time_ns", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.sim_time_ns()}); }},
      {"seq", "", Shape::kScalar, [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.seq()}); }},
      {"frames_not_recorded", "", Shape::kScalar,
       [](const Msg& m, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{m.frames_not_recorded()}); }},
  };
  static constexpr const char* items_name = "frames";
  static constexpr const char* item_noun = "frame";
  static constexpr std::size_t max_items = 256;
  static const std::vector<Item>& items(const Msg& m) { return m.frames(); }
  static std::string hex(const Item& f) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string data;
    for (std::size_t k = 0; k < f.len() && k < f.data().size(); ++k) {
      data += kHex[f.data()[k] >> 4];
      data += kHex[f.data()[k] & 0xF];
    }
    return data;
  }
  static constexpr Field<Item> item_fields[] = {
      {"timestamp_us", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{f.timestamp_us()}); }},
      {"id", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{f.id()}); }},
      {"len", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{f.len()}); }},
      {"data", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(hex(f)); }},
      {"tx", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{f.tx()}); }},
      {"extended", "", Shape::kScalar, [](const Item& f, std::vector<Cell>& o) { o.emplace_back(std::uint64_t{f.extended()}); }},
  };
};

template <class Msg>
constexpr bool kHasItems = !std::is_same_v<typename Table<Msg>::Item, NoItem>;

// The field of `Msg` named `name`; nullptr if it has none.
template <class Msg>
const Field<Msg>* find(std::string_view name) {
  for (const Field<Msg>& f : Table<Msg>::fields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

// A field's values as numbers (text values are skipped).
template <class Msg>
std::vector<double> numbers(const Field<Msg>& f, const Msg& m) {
  std::vector<Cell> cells;
  f.get(m, cells);
  std::vector<double> out;
  for (const Cell& c : cells) {
    if (const auto* d = std::get_if<double>(&c)) out.push_back(*d);
    if (const auto* x = std::get_if<float>(&c)) out.push_back(static_cast<double>(*x));
    if (const auto* i = std::get_if<std::int64_t>(&c)) out.push_back(static_cast<double>(*i));
    if (const auto* u = std::get_if<std::uint64_t>(&c)) out.push_back(static_cast<double>(*u));
  }
  return out;
}

}  // namespace hil::logs::fields
