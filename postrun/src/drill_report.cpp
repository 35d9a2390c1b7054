#include "drill_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/core/bldc.hpp"
#include "hil/dds/topics.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/report/events.hpp"
#include "hil/report/html.hpp"
#include "run_summary.hpp"

namespace hil::cli {

namespace {

constexpr double kToDeg = 180.0 / M_PI;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string rotors_text(const std::vector<int>& r) {
  std::string s;
  for (int i : r) s += (s.empty() ? "" : ",") + std::to_string(i + 1);
  return s;
}

std::string fault_text(const config::Fault& f) {
  std::string s = config::to_string(f.kind);
  if (!f.rotors.empty()) s += " rotor " + rotors_text(f.rotors);
  if (!f.node.empty()) s += " " + f.node;
  return s;
}

struct Trace {
  std::vector<double> t, e_p, rate, roll, pitch, yaw, z;
  std::vector<std::vector<double>> omega_t, omega;  // per rotor, from the ESC telemetry
  std::vector<double> ctl_t;
  std::vector<std::uint32_t> saturated;
  std::vector<report::RunEvent> events;  // in simulated-time order, repeats folded
};

Trace read_trace(const config::RunConfig& rc, int n, nlohmann::json& log_info) {
  Trace tr;
  tr.omega_t.resize(static_cast<size_t>(n));
  tr.omega.resize(static_cast<size_t>(n));
  msg::VehicleStatePubSubType state_type;
  msg::EscTelemetryPubSubType tel_type;
  msg::ControllerStatusPubSubType status_type;
  msg::RunEventPubSubType event_type;
  msg::VehicleState state;
  msg::EscTelemetry tel;
  msg::ControllerStatus status;
  msg::RunEvent ev;
  std::map<std::uint16_t, std::string> topic_of;
  const std::string path = rc.run_dir + "/run.hlog";
  try {
    logs::RunLogReader reader;
    reader.open(path);
    logs::Record rec;
    while (reader.next(rec)) {
      if (const auto* sch = std::get_if<logs::SchemaRecord>(&rec.body)) {
        topic_of[sch->topic_id] = sch->topic_name;
        continue;
      }
      const auto* d = std::get_if<logs::DataRecord>(&rec.body);
      if (d == nullptr) continue;
      const std::string& topic = topic_of[d->topic_id];
      if (topic == dds::topics::kVehicleState && logs::deserialize_sample(state_type, d->payload, state)) {
        const Eigen::Vector3d p(state.p_W_m().data());
        const Eigen::Quaterniond q(state.q_WB()[0], state.q_WB()[1], state.q_WB()[2], state.q_WB()[3]);
        const Eigen::Matrix3d R = q.normalized().toRotationMatrix();  // Rz(yaw) Ry(pitch) Rx(roll)
        tr.t.push_back(1e-9 * static_cast<double>(state.sim_time_ns()));
        tr.e_p.push_back((p - rc.p_ref_W_m).norm());
        tr.z.push_back(p.z());
        tr.rate.push_back(Eigen::Vector3d(state.omega_B_radps().data()).norm());
        tr.roll.push_back(std::atan2(R(2, 1), R(2, 2)) * kToDeg);
        tr.pitch.push_back(-std::asin(std::clamp(R(2, 0), -1.0, 1.0)) * kToDeg);
        tr.yaw.push_back(std::atan2(R(1, 0), R(0, 0)) * kToDeg);
      } else if (topic == dds::topics::kEscTelemetry && logs::deserialize_sample(tel_type, d->payload, tel)) {
        for (int i = 0; i < n && i < static_cast<int>(tel.rotors().size()); ++i) {
          tr.omega_t[static_cast<size_t>(i)].push_back(1e-9 * static_cast<double>(tel.sim_time_ns()));
          tr.omega[static_cast<size_t>(i)].push_back(tel.rotors()[static_cast<size_t>(i)].omega_radps());
        }
      } else if (topic == dds::topics::kControllerStatus && logs::deserialize_sample(status_type, d->payload, status)) {
        tr.ctl_t.push_back(1e-9 * static_cast<double>(status.sim_time_ns()));
        tr.saturated.push_back(status.saturated_rotors_mask());
      } else if (topic == dds::topics::kRunEvent && logs::deserialize_sample(event_type, d->payload, ev)) {
        tr.events.push_back({1e-9 * static_cast<double>(ev.sim_time_ns()), std::string(ev.node()), std::string(ev.kind()), std::string(ev.text()),
                             static_cast<int>(ev.severity()), 1});
      }
    }
    log_info = {{"path", path}, {"clean_close", reader.stats().index_present}, {"damaged_regions", reader.stats().damaged_region_count}};
  } catch (const std::exception& e) {
    log_info = {{"path", path}, {"error", e.what()}};
  }
  std::stable_sort(tr.events.begin(), tr.events.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  // The nodes repeat "ready" every 100 ms until the plant starts (about 20 times in HIL):
  // listed once, with its count (hil/report/events.hpp).
  tr.events = report::fold_repeated_events(tr.events);
  return tr;
}

}  // namespace

nlohmann::json write_drill_report(const config::RunConfig& rc, const config::AirframeFile& af, const SessionResult& session) {
  const core::Airframe& airframe = af.airframe;
  const int n = airframe.n_rotors();
  nlohmann::json r;
  nlohmann::json log_info;
  const Trace tr = read_trace(rc, n, log_info);
  r["drill"] = rc.drill;
  r["airframe"] = airframe.name;
  r["wiring"] = config::to_string(rc.wiring);
  r["time_mode"] = config::to_string(rc.time_mode);
  r["seed"] = rc.seed;
  r["exit_reason"] = session.exit_reason;
  r["log"] = log_info;

  // The fault: the first scheduled one; process faults at the time they were carried out.
  double t_fault = kNaN;
  std::string fault_what = "none";
  nlohmann::json faults = nlohmann::json::array();
  for (const config::Fault& f : rc.faults) {
    faults.push_back({{"at_s", f.t_s}, {"kind", config::to_string(f.kind)}, {"what", fault_text(f)}});
  }
  if (!rc.faults.empty()) {
    t_fault = rc.faults.front().t_s;
    fault_what = fault_text(rc.faults.front());
    for (const ExecutedFault& e : session.executed) {
      if (rc.faults.front().kind >= config::FaultKind::kCanBabble && e.what.rfind(config::to_string(rc.faults.front().kind), 0) == 0) {
        t_fault = e.sim_s;
        break;
      }
    }
  }
  r["faults"] = faults;
  nlohmann::json executed = nlohmann::json::array();
  for (const ExecutedFault& e : session.executed) executed.push_back({{"sim_s", e.sim_s}, {"what", e.what}});
  r["executed_by_runner"] = executed;
  r["fault_time_s"] = num_or_null(t_fault);
  const double t0 = std::isfinite(t_fault) ? t_fault : 0.0;

  // Detection and controller switches.
  double t_detect = kNaN;
  std::string detect_text;
  bool no_static_hover = false;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : tr.events) {
    events.push_back({{"sim_s", e.t_s}, {"node", e.node}, {"kind", e.kind}, {"text", e.text}, {"count", e.count}});
    if (e.kind == "loss_detected" && !std::isfinite(t_detect) && e.t_s >= t0 - 1e-9) {
      t_detect = e.t_s;
      detect_text = e.text;
    }
    no_static_hover |= e.kind == "no_static_hover";
  }
  r["events"] = events;
  r["detection_latency_s"] = std::isfinite(t_detect) ? nlohmann::json(t_detect - t0) : nlohmann::json(nullptr);
  r["detection"] = detect_text;

  // Peak position error after the fault, and recovery of static hover.
  double peak = 0.0, t_peak = kNaN, t_recovered = kNaN;
  double ok_since = kNaN;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < t0) continue;
    if (tr.e_p[k] > peak) {
      peak = tr.e_p[k];
      t_peak = tr.t[k];
    }
    const bool ok = tr.e_p[k] < kRecoveredPositionErrorM && tr.rate[k] < kRecoveredAngularRateRadps;
    if (!ok) {
      ok_since = kNaN;
      t_recovered = kNaN;
    } else if (!std::isfinite(ok_since)) {
      ok_since = tr.t[k];
    }
    if (ok && !std::isfinite(t_recovered) && tr.t[k] - ok_since >= kRecoveredHoldS) t_recovered = ok_since;
  }
  r["peak_position_error_m"] = peak;
  r["peak_after_fault_s"] = std::isfinite(t_peak) ? nlohmann::json(t_peak - t0) : nlohmann::json(nullptr);
  r["recovery_time_s"] = std::isfinite(t_recovered) ? nlohmann::json(std::max(0.0, t_recovered - t0)) : nlohmann::json(nullptr);

  // Final state.
  const nlohmann::json plant = read_json_file(rc.run_dir + "/plant_stats.json");
  const bool on_ground = plant.value("on_ground", false) || (!tr.z.empty() && tr.z.back() <= rc.ground_z_m + 0.05);
  if (!tr.t.empty()) {
    r["final_position_error_m"] = tr.e_p.back();
    r["final_angular_rate_radps"] = tr.rate.back();
    r["final_rpy_deg"] = {tr.roll.back(), tr.pitch.back(), tr.yaw.back()};
    r["sim_s"] = tr.t.back();
  } else {
    r["final_position_error_m"] = nullptr;
    r["sim_s"] = 0.0;
  }
  r["on_ground"] = on_ground;
  nlohmann::json speeds = nlohmann::json::array(), energy = nlohmann::json::array(), sat = nlohmann::json::array();
  // Energy per motor: P = e i of the BLDC model (seed 003 eqs. 12-15) over the reported
  // speeds, dw/dt by finite differences, E = integral P dt (eq. 15).
  const core::BldcParams bldc;
  for (int i = 0; i < n; ++i) {
    const auto& t = tr.omega_t[static_cast<size_t>(i)];
    const auto& w = tr.omega[static_cast<size_t>(i)];
    speeds.push_back(w.empty() ? nlohmann::json(nullptr) : nlohmann::json(w.back()));
    double E = 0.0;
    for (std::size_t k = 1; k < w.size(); ++k) {
      const double dt = t[k] - t[k - 1];
      if (dt <= 0) continue;
      const auto e = core::bldc_electrical(bldc, w[k], (w[k] - w[k - 1]) / dt, airframe.rotors[static_cast<size_t>(i)].c_tau_Nms2);
      E += e.power_W * dt;
    }
    energy.push_back(E);
    std::uint64_t s = 0;
    for (std::uint32_t m : tr.saturated) s += (m >> i) & 1u;
    sat.push_back(tr.saturated.empty() ? 0.0 : static_cast<double>(s) / static_cast<double>(tr.saturated.size()));
  }
  r["final_rotor_speeds_radps"] = speeds;
  r["energy_J_per_motor"] = energy;
  r["saturated_fraction_per_rotor"] = sat;
  const nlohmann::json bridge = read_json_file(rc.run_dir + "/bridge_stats.json");
  // Bus load (docs/dronecan.md): the vehicle's own traffic per simulated second, the whole bus per wall second.
  const bool hil_wiring = rc.wiring == config::Wiring::kHil;
  r["can_vehicle_bus_load_per_sim_s"] = hil_wiring ? num_or_null(bridge.value("vehicle_bus_load_per_sim_s", kNaN)) : nlohmann::json(nullptr);
  r["can_bus_load_per_wall_s"] = hil_wiring ? num_or_null(bridge.value("bus_load_per_wall_s", kNaN)) : nlohmann::json(nullptr);
  if (rc.wiring == config::Wiring::kHil) r["can"] = bridge;

  // Verdict: recovered = static hover held after the fault; lost = on the ground, no static
  // hover left, or the run could not go on; degraded = airborne but not settled.
  const double final_err = r["final_position_error_m"].is_number() ? r["final_position_error_m"].get<double>() : kNaN;
  std::string verdict, why;
  std::string stopped_because;  // what the node that ended the run said (e.g. a silent peer)
  for (const auto& e : r["events"]) {
    if (e.value("kind", "") == "peer_silent") {
      stopped_because = " (" + e.value("node", "") + ": " + e.value("text", "") + ")";
      break;
    }
  }
  if (on_ground || tr.t.empty() || !(final_err < 1.0) || session.exit_reason != "completed") {
    verdict = "lost";
    why = on_ground ? "on the ground" : session.exit_reason != "completed" ? "run ended: " + session.exit_reason + stopped_because
                                                                           : "position error " + fmt("%.2f", final_err) + " m";
  } else if (no_static_hover) {
    verdict = "lost";
    why = "the remaining rotors cannot hover statically";
  } else if (std::isfinite(t_recovered)) {
    verdict = "recovered";
    why = "static hover within " + fmt("%.2f", t_recovered - t0) + " s";
  } else {
    verdict = "degraded";
    why = "airborne, but static hover not held for 2 s (final error " + fmt("%.3f", final_err) + " m)";
  }
  r["verdict"] = verdict;
  r["verdict_reason"] = why;
  r["static_hover_lost"] = verdict == "lost" || no_static_hover;
  r["fault"] = fault_what;

  // The HTML page.
  report::HtmlReport h;
  h.title = "Drill " + rc.drill + ": " + verdict;
  h.verdict = verdict;
  h.summary = {{"airframe", airframe.name},
               {"wiring / time", std::string(config::to_string(rc.wiring)) + " / " + config::to_string(rc.time_mode)},
               {"fault", fault_what + (std::isfinite(t_fault) ? " at " + fmt("%.3f", t_fault) + " s" : "")},
               {"verdict", verdict + ": " + why},
               {"detection latency", std::isfinite(t_detect) ? fmt("%.3f s", t_detect - t0) + " (" + detect_text + ")" : "-"},
               {"peak position error", fmt("%.3f m", peak) + (std::isfinite(t_peak) ? fmt(", %.2f s after the fault", t_peak - t0) : "")},
               {"recovery time", std::isfinite(t_recovered) ? fmt("%.2f s", t_recovered - t0) : "-"},
               {"exit", session.exit_reason}};
  auto series = [](const std::string& name, const std::vector<double>& t, const std::vector<double>& y) {
    return report::Series{name, t, y};
  };
  h.plots.push_back({"Position error |p - p_r|", "m", {series("|e_p|", tr.t, tr.e_p)}});
  h.plots.push_back({"Attitude", "deg", {series("roll", tr.t, tr.roll), series("pitch", tr.t, tr.pitch), series("yaw", tr.t, tr.yaw)}});
  h.plots.push_back({"Angular rate |omega|", "rad/s", {series("|omega|", tr.t, tr.rate)}});
  report::Plot rotor_plot{"Rotor speeds (ESC telemetry)", "rad/s", {}};
  for (int i = 0; i < n; ++i) rotor_plot.series.push_back(series("rotor " + std::to_string(i + 1), tr.omega_t[static_cast<size_t>(i)], tr.omega[static_cast<size_t>(i)]));
  h.plots.push_back(rotor_plot);
  for (const config::Fault& f : rc.faults) h.marks.push_back({f.t_s, fault_text(f), "fault"});
  for (const ExecutedFault& e : session.executed) h.marks.push_back({e.sim_s, e.what, "info"});
  for (const auto& e : tr.events) {
    if (e.kind == "loss_detected") h.marks.push_back({e.t_s, "detected: " + e.text, "detection"});
    if (e.kind == "switched_to_failed" || e.kind == "switched_to_healthy" || e.kind == "no_static_hover") h.marks.push_back({e.t_s, e.kind, "info"});
  }
  if (std::isfinite(t_recovered)) h.marks.push_back({t_recovered, "static hover recovered", "recovery"});
  for (const auto& e : tr.events) h.events.push_back(report::event_line(e));
  std::ofstream(rc.run_dir + "/report.html") << report::render_html(h);
  std::ofstream(rc.run_dir + "/report.json") << r.dump(2) << "\n";
  return r;
}

std::string drill_report_text(const nlohmann::json& r) {
  std::ostringstream o;
  auto num = [&](const char* key, const char* f) {
    return r.contains(key) && r[key].is_number() ? fmt(f, r[key].get<double>()) : std::string("-");
  };
  o << "drill " << r.value("drill", "") << ": " << r["verdict"].get<std::string>() << " (" << r["verdict_reason"].get<std::string>() << ")\n";
  o << "  fault               " << r.value("fault", "none") << (r["fault_time_s"].is_number() ? " at " + num("fault_time_s", "%.3f") + " s" : "") << "\n";
  o << "  detection latency   " << num("detection_latency_s", "%.3f") << " s" << (r.value("detection", "").empty() ? "" : "  (" + r["detection"].get<std::string>() + ")") << "\n";
  o << "  peak position error " << num("peak_position_error_m", "%.3f") << " m, " << num("peak_after_fault_s", "%.2f") << " s after the fault\n";
  o << "  recovery time       " << num("recovery_time_s", "%.2f") << " s (|e_p| < 0.1 m and |omega| < 0.05 rad/s held 2 s)\n";
  if (r.contains("final_rpy_deg")) {
    const auto& a = r["final_rpy_deg"];
    o << "  final attitude      roll " << fmt("%.1f", a[0].get<double>()) << ", pitch " << fmt("%.1f", a[1].get<double>())
      << ", yaw " << fmt("%.1f", a[2].get<double>()) << " deg; position error " << num("final_position_error_m", "%.3f") << " m\n";
  }
  o << "  rotor speeds        ";
  for (const auto& w : r["final_rotor_speeds_radps"]) o << (w.is_number() ? fmt("%.0f ", w.get<double>()) : std::string("- "));
  o << "rad/s\n  energy per motor    ";
  for (const auto& e : r["energy_J_per_motor"]) o << fmt("%.0f ", e.get<double>());
  o << "J\n";
  if (r["can_vehicle_bus_load_per_sim_s"].is_number()) {
    o << "  CAN bus load        vehicle " << fmt("%.1f", 100 * r["can_vehicle_bus_load_per_sim_s"].get<double>())
      << " % of 1 Mbit/s per simulated s; whole bus "
      << (r["can_bus_load_per_wall_s"].is_number() ? fmt("%.1f", 100 * r["can_bus_load_per_wall_s"].get<double>()) : std::string("-"))
      << " % per wall s\n";
  }
  return o.str();
}

}  // namespace hil::cli
