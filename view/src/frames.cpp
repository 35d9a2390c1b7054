#include "hil/view/frames.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string_view>

#include "hil/logs/fields.hpp"

namespace hil::view {

namespace {

// Numbers with 6 significant digits: plenty for a screen, a third of the bytes of 17.
void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  out += buf;
}

template <class Range>
void append_array(std::string& out, const Range& values) {
  out += '[';
  bool first = true;
  for (const double v : values) {
    if (!first) out += ',';
    append_number(out, v);
    first = false;
  }
  out += ']';
}

void append_field(std::string& out, const char* key) {
  if (out.size() > 1) out += ',';
  out += '"';
  out += key;
  out += "\":";
}

// A field of the message under its name in the field table (hil/logs/fields.hpp), as the
// CSV export and node replay name and read it.
template <class Msg>
void append_table_field(std::string& out, const Msg& m, std::string_view name) {
  const logs::fields::Field<Msg>* f = logs::fields::find<Msg>(name);
  if (f == nullptr) {
    throw std::logic_error("view: no field '" + std::string(name) + "' in the table of " + logs::fields::Table<Msg>::type_name);
  }
  append_field(out, f->name);
  append_array(out, logs::fields::numbers(*f, m));
}

// Roll, pitch, yaw in degrees of R = Rz(yaw) Ry(pitch) Rx(roll), as the drill report has them.
Eigen::Vector3d rpy_deg(const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R = q_WB.normalized().toRotationMatrix();
  constexpr double kToDeg = 180.0 / std::numbers::pi;
  return {std::atan2(R(2, 1), R(2, 2)) * kToDeg, -std::asin(std::clamp(R(2, 0), -1.0, 1.0)) * kToDeg,
          std::atan2(R(1, 0), R(0, 0)) * kToDeg};
}

}  // namespace

const char* mode_name(msg::ControllerMode m) {
  switch (m) {
    case msg::CONTROLLER_MODE_DISARMED:
      return "disarmed";
    case msg::CONTROLLER_MODE_NOMINAL:
      return "nominal";
    case msg::CONTROLLER_MODE_FAILSAFE:
      return "failsafe";
  }
  return "unknown";
}

std::string frame_json(std::uint64_t seq, const msg::VehicleState& state, const Eigen::Vector3d& p_ref_W_m,
                       const msg::RotorCommand* command, const msg::EscTelemetry* telemetry,
                       const msg::ControllerStatus* status, double can_bus_load) {
  const Eigen::Vector3d p(state.p_W_m().data());
  const Eigen::Vector3d e_p = p - p_ref_W_m;
  const auto& q = state.q_WB();
  std::string out = "{";
  out.reserve(512);
  append_field(out, "seq");
  out += std::to_string(seq);
  append_field(out, "t");
  append_number(out, 1e-9 * static_cast<double>(state.sim_time_ns()));
  append_table_field(out, state, "p_W_m");
  append_table_field(out, state, "q_WB");
  append_field(out, "rpy_deg");
  append_array(out, rpy_deg(Eigen::Quaterniond(q[0], q[1], q[2], q[3])));
  append_field(out, "e_p_W_m");
  append_array(out, e_p);
  append_field(out, "e_p_m");
  append_number(out, e_p.norm());
  append_table_field(out, state, "omega_B_radps");
  append_field(out, "rotor_cmd_radps");
  if (command != nullptr) {
    append_array(out, command->omega_cmd_radps());
  } else {
    out += "null";
  }
  append_field(out, "rotor_esc_radps");
  if (telemetry != nullptr) {
    std::vector<double> omega;
    for (const msg::RotorTelemetry& r : telemetry->rotors()) omega.push_back(r.online() ? r.omega_radps() : NAN);
    append_array(out, omega);
  } else {
    out += "null";
  }
  append_field(out, "saturated_mask");
  out += std::to_string(status != nullptr ? status->saturated_rotors_mask() : 0u);
  append_field(out, "failed_mask");
  out += std::to_string(status != nullptr ? status->failed_rotors_mask() : 0u);
  append_field(out, "disabled_mask");
  out += std::to_string(command != nullptr ? command->disabled_rotors_mask() : 0u);
  append_field(out, "mode");
  out += command != nullptr ? std::string("\"") + mode_name(command->controller_mode()) + "\"" : "null";
  append_field(out, "can_bus_load");
  append_number(out, can_bus_load);
  out += '}';
  return out;
}

void JsonRing::push(std::string json) {
  items_.push_back(std::move(json));
  if (items_.size() > capacity_) {
    items_.pop_front();
    ++first_;
  }
}

std::string JsonRing::page(const char* key, std::uint64_t since, std::size_t max) const {
  const std::uint64_t from = std::max(since, first_);
  const std::uint64_t to = std::min<std::uint64_t>(next(), from + max);
  std::string out = "{\"next\":" + std::to_string(std::max(to, since)) + ",\"first_held\":" + std::to_string(first_) +
                    ",\"" + key + "\":[";
  for (std::uint64_t i = from; i < to; ++i) {
    if (i != from) out += ',';
    out += items_[static_cast<std::size_t>(i - first_)];
  }
  out += "]}";
  return out;
}

double frame_period_s(double duration_s, std::size_t max_frames) {
  return std::max(0.02, duration_s / static_cast<double>(std::max<std::size_t>(max_frames, 1)));
}

}  // namespace hil::view
