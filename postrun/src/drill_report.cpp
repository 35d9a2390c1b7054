#include "hil/postrun/drill_report.hpp"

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
#include "hil/postrun/events.hpp"
#include "hil/postrun/html.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::postrun {

namespace {

constexpr double kToDeg = 180.0 / M_PI;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

struct Trace {
  std::vector<double> t, e_p, rate, roll, pitch, yaw, z;
  std::vector<std::vector<double>> omega_t, omega;  // per rotor, from the ESC telemetry
  std::vector<double> ctl_t;
  std::vector<std::uint32_t> saturated;
  std::vector<StatusSample> status;  // the controller's own view of its rotors
  std::vector<RunEvent> events;  // in simulated-time order, repeats folded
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
      if (const auto* e = std::get_if<logs::EventRecord>(&rec.body); e != nullptr && e->text.rfind("intruder: ", 0) == 0) {
        // The recorder's own finding (a topic only it takes), at the simulated time it had reached.
        tr.events.push_back({tr.t.empty() ? 0.0 : tr.t.back(), e->source_node, "intruder", e->text.substr(10), 2, 1});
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
        tr.status.push_back({tr.ctl_t.back(), status.failed_rotors_mask()});
      } else if (topic == dds::topics::kRunEvent && logs::deserialize_sample(event_type, d->payload, ev)) {
        tr.events.push_back({1e-9 * static_cast<double>(ev.sim_time_ns()), std::string(ev.node()), std::string(ev.kind()),
                             std::string(ev.text()), static_cast<int>(ev.severity()), 1});
      }
    }
    log_info = {
        {"path", path}, {"clean_close", reader.stats().index_present}, {"damaged_regions", reader.stats().damaged_region_count}};
  } catch (const std::exception& e) {
    log_info = {{"path", path}, {"error", e.what()}};
  }
  std::stable_sort(tr.events.begin(), tr.events.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  // The nodes repeat "ready" every 100 ms until the plant starts (about 20 times in HIL):
  // listed once, with its count (hil/postrun/events.hpp).
  tr.events = fold_repeated_events(tr.events);
  return tr;
}

// The fault the drill is about: the first scheduled one; a process fault (or the babbling
// node) at the time the runner carried it out.
struct FaultTiming {
  double t_s = kNaN;  // NaN: a drill without faults
  std::string what = "none";
};

FaultTiming first_fault(const config::RunConfig& rc, const launch::SessionResult& session) {
  FaultTiming f;
  if (rc.faults.empty()) return f;
  const config::Fault& first = rc.faults.front();
  f.t_s = first.t_s;
  f.what = config::fault_text(first);
  for (const launch::ExecutedFault& e : session.executed) {
    if (first.info().by == config::FaultActor::kRunner && e.what.rfind(config::to_string(first.kind), 0) == 0) {
      f.t_s = e.sim_s;
      break;
    }
  }
  return f;
}

// The controller's detection of the loss (the first after the fault) and what else its
// events tell the verdict.
struct Detection {
  double t_s = kNaN;  // NaN: not detected
  std::string text;
  bool no_static_hover = false;
  std::string stopped_because;  // " (node: text)" of the first peer_silent or intruder event, or ""
  std::string intruder;         // "node: text" of the first intruder event, or ""
};

Detection find_detection(const std::vector<RunEvent>& events, double fault_s) {
  Detection d;
  for (const RunEvent& e : events) {
    if (e.kind == "loss_detected" && !std::isfinite(d.t_s) && e.t_s >= fault_s - 1e-9) {
      d.t_s = e.t_s;
      d.text = e.text;
    }
    d.no_static_hover |= e.kind == "no_static_hover";
    if (e.kind == "intruder" && d.intruder.empty()) d.intruder = e.node + ": " + e.text;
    if ((e.kind == "peer_silent" || e.kind == "intruder") && d.stopped_because.empty()) {
      d.stopped_because = " (" + e.node + ": " + (e.kind == "intruder" ? "intruder: " : "") + e.text + ")";
    }
  }
  return d;
}

// Everything the report says, once computed.
struct Figures {
  FaultTiming fault;
  double t0 = 0.0;  // the fault's time, 0 without one: latencies are counted from it
  Detection detection;
  std::string detection_source;  // DetectionReport::source
  Recovery recovery;
  bool on_ground = false;
  Verdict verdict;
};

// The detection as the controller reported it (controller_detection); the event's words
// when it gave any.
void apply_detection_report(const Trace& tr, bool has_fault, Figures& fig) {
  const DetectionReport dr = controller_detection(tr.status, fig.detection.t_s, fig.t0);
  fig.detection.t_s = dr.t_s;
  fig.detection_source = dr.source;
  if (!has_fault || !fig.detection.text.empty()) return;
  if (dr.source == "not reported") {
    fig.detection.text = "not reported (the controller wrote no hil/controller_status and no loss_detected event)";
  } else if (!std::isfinite(dr.t_s)) {
    fig.detection.text = "not detected (the controller's status never marked a rotor failed)";
  } else {
    fig.detection.text = "failed_rotors_mask set in hil/controller_status";
  }
}

nlohmann::json since_fault(double t_s, double t0) {
  return std::isfinite(t_s) ? nlohmann::json(t_s - t0) : nlohmann::json(nullptr);
}

void add_fault_and_events(const config::RunConfig& rc, const launch::SessionResult& session, const Trace& tr, const Figures& fig,
                          nlohmann::json& r) {
  nlohmann::json faults = nlohmann::json::array();
  for (const config::Fault& f : rc.faults) {
    faults.push_back({{"at_s", f.t_s}, {"kind", config::to_string(f.kind)}, {"what", config::fault_text(f)}});
  }
  r["faults"] = faults;
  nlohmann::json executed = nlohmann::json::array();
  for (const launch::ExecutedFault& e : session.executed) executed.push_back({{"sim_s", e.sim_s}, {"what", e.what}});
  r["executed_by_runner"] = executed;
  r["fault_time_s"] = num_or_null(fig.fault.t_s);
  r["fault"] = fig.fault.what;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : tr.events) {
    events.push_back({{"sim_s", e.t_s}, {"node", e.node}, {"kind", e.kind}, {"text", e.text}, {"count", e.count}});
  }
  r["events"] = events;
  r["detection_latency_s"] = since_fault(fig.detection.t_s, fig.t0);
  r["detection"] = fig.detection.text;
  r["detection_source"] = fig.detection_source;
  r["peak_position_error_m"] = fig.recovery.peak_position_error_m;
  r["peak_after_fault_s"] = since_fault(fig.recovery.peak_at_s, fig.t0);
  r["recovery_time_s"] = std::isfinite(fig.recovery.recovered_at_s)
                             ? nlohmann::json(std::max(0.0, fig.recovery.recovered_at_s - fig.t0))
                             : nlohmann::json(nullptr);
}

void add_final_state(const Trace& tr, bool on_ground, nlohmann::json& r) {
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
}

// Energy of one motor: P = e i of the BLDC model (seed 003 eqs. 12-15) over the reported
// speeds, dw/dt by finite differences, E = integral P dt (eq. 15).
double motor_energy_J(const std::vector<double>& t, const std::vector<double>& w, double c_tau_Nms2) {
  const core::BldcParams bldc;
  double E = 0.0;
  for (std::size_t k = 1; k < w.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    if (dt <= 0) continue;
    E += core::bldc_electrical(bldc, w[k], (w[k] - w[k - 1]) / dt, c_tau_Nms2).power_W * dt;
  }
  return E;
}

void add_rotor_figures(const Trace& tr, const core::Airframe& airframe, nlohmann::json& r) {
  nlohmann::json speeds = nlohmann::json::array(), energy = nlohmann::json::array(), sat = nlohmann::json::array();
  for (int i = 0; i < airframe.n_rotors(); ++i) {
    const auto& t = tr.omega_t[static_cast<size_t>(i)];
    const auto& w = tr.omega[static_cast<size_t>(i)];
    speeds.push_back(w.empty() ? nlohmann::json(nullptr) : nlohmann::json(w.back()));
    energy.push_back(motor_energy_J(t, w, airframe.rotors[static_cast<size_t>(i)].c_tau_Nms2));
    std::uint64_t s = 0;
    for (std::uint32_t m : tr.saturated) s += (m >> i) & 1u;
    sat.push_back(tr.saturated.empty() ? 0.0 : static_cast<double>(s) / static_cast<double>(tr.saturated.size()));
  }
  r["final_rotor_speeds_radps"] = speeds;
  r["energy_J_per_motor"] = energy;
  r["saturated_fraction_per_rotor"] = sat;
}

// Bus load (docs/dronecan.md): the vehicle's own traffic per simulated second, the whole bus per wall second.
void add_bus_load(const config::RunConfig& rc, nlohmann::json& r) {
  const nlohmann::json bridge = read_json_file(rc.run_dir + "/bridge_stats.json");
  const bool hil_wiring = rc.wiring == config::Wiring::kHil;
  r["can_vehicle_bus_load_per_sim_s"] =
      hil_wiring ? num_or_null(bridge.value("vehicle_bus_load_per_sim_s", kNaN)) : nlohmann::json(nullptr);
  r["can_bus_load_per_wall_s"] = hil_wiring ? num_or_null(bridge.value("bus_load_per_wall_s", kNaN)) : nlohmann::json(nullptr);
  if (hil_wiring) r["can"] = bridge;
}

// HIL rotors whose ESC is not wired to the plant (1-based), flown on its telemetry, and how
// old the report each tick flew on was (the plant's figures).
void add_rotors_on_telemetry(const config::RunConfig& rc, nlohmann::json& r) {
  if (!rc.any_on_telemetry()) return;  // reports of wired runs unchanged
  const nlohmann::json plant = read_json_file(rc.run_dir + "/plant_stats.json");
  const nlohmann::json per_rotor = plant.value("rotors_on_telemetry", nlohmann::json::array());
  nlohmann::json rotors = nlohmann::json::array();
  double mean_sum = 0.0, max_ms = 0.0;
  for (const auto& o : per_rotor) {
    rotors.push_back(o.value("rotor", 0));
    mean_sum += o.value("age_mean_ms", 0.0);
    max_ms = std::max(max_ms, o.value("age_max_ms", 0.0));
  }
  r["rotors_on_telemetry"] = rotors;
  r["foreign_escs"] = nlohmann::json::array();
  for (const int k : rc.foreign_escs) r["foreign_escs"].push_back(k + 1);
  r["telemetry_age_ms"] = {{"mean", per_rotor.empty() ? 0.0 : mean_sum / static_cast<double>(per_rotor.size())}, {"max", max_ms}};
  r["telemetry"] = per_rotor;
}

nlohmann::json report_json(const config::RunConfig& rc, const core::Airframe& airframe, const launch::SessionResult& session,
                           const Trace& tr, const Figures& fig, const nlohmann::json& log_info) {
  nlohmann::json r;
  r["drill"] = rc.drill;
  r["airframe"] = airframe.name;
  r["wiring"] = config::to_string(rc.wiring);
  r["time_mode"] = config::to_string(rc.time_mode);
  r["seed"] = rc.seed;
  r["exit_reason"] = session.exit_reason;
  r["controller"] = {{"command", rc.controller_command.empty() ? "hil-controller" : rc.controller_command},
                     {"version", rc.controller_version.empty() ? nlohmann::json(nullptr) : nlohmann::json(rc.controller_version)},
                     {"built_in", rc.controller_command.empty()}};
  r["log"] = log_info;
  add_fault_and_events(rc, session, tr, fig, r);
  add_final_state(tr, fig.on_ground, r);
  add_rotor_figures(tr, airframe, r);
  add_bus_load(rc, r);
  add_rotors_on_telemetry(rc, r);
  r["verdict"] = fig.verdict.verdict;
  r["verdict_reason"] = fig.verdict.why;
  r["static_hover_lost"] = fig.verdict.verdict == "lost" || fig.detection.no_static_hover;
  return r;
}

std::vector<std::pair<std::string, std::string>> html_summary(const config::RunConfig& rc, const core::Airframe& airframe,
                                                              const launch::SessionResult& session, const Figures& fig) {
  const double t0 = fig.t0;
  const Detection& d = fig.detection;
  const Recovery& rec = fig.recovery;
  return {{"airframe", airframe.name},
          {"controller", rc.controller_command.empty() ? "hil-controller" : rc.controller_command +
                                                                                (rc.controller_version.empty() ? "" : " (" + rc.controller_version + ")")},
          {"wiring / time", std::string(config::to_string(rc.wiring)) + " / " + config::to_string(rc.time_mode)},
          {"fault", fig.fault.what + (std::isfinite(fig.fault.t_s) ? " at " + fmt("%.3f", fig.fault.t_s) + " s" : "")},
          {"verdict", fig.verdict.verdict + ": " + fig.verdict.why},
          {"detection latency", std::isfinite(d.t_s) ? fmt("%.3f s", d.t_s - t0) + " (" + d.text + ")" : d.text.empty() ? "-" : d.text},
          {"peak position error", fmt("%.3f m", rec.peak_position_error_m) +
                                      (std::isfinite(rec.peak_at_s) ? fmt(", %.2f s after the fault", rec.peak_at_s - t0) : "")},
          {"recovery time", std::isfinite(rec.recovered_at_s) ? fmt("%.2f s", rec.recovered_at_s - t0) : "-"},
          {"exit", session.exit_reason}};
}

void add_plots(const Trace& tr, int n_rotors, HtmlReport& h) {
  h.plots.push_back({"Position error |p - p_r|", "m", {Series{"|e_p|", tr.t, tr.e_p}}});
  h.plots.push_back(
      {"Attitude", "deg", {Series{"roll", tr.t, tr.roll}, Series{"pitch", tr.t, tr.pitch}, Series{"yaw", tr.t, tr.yaw}}});
  h.plots.push_back({"Angular rate |omega|", "rad/s", {Series{"|omega|", tr.t, tr.rate}}});
  Plot rotor_plot{"Rotor speeds (ESC telemetry)", "rad/s", {}};
  for (int i = 0; i < n_rotors; ++i) {
    rotor_plot.series.push_back(
        Series{"rotor " + std::to_string(i + 1), tr.omega_t[static_cast<size_t>(i)], tr.omega[static_cast<size_t>(i)]});
  }
  h.plots.push_back(rotor_plot);
}

void add_marks_and_events(const config::RunConfig& rc, const launch::SessionResult& session, const Trace& tr, const Figures& fig,
                          HtmlReport& h) {
  for (const config::Fault& f : rc.faults) h.marks.push_back({f.t_s, config::fault_text(f), "fault"});
  for (const launch::ExecutedFault& e : session.executed) h.marks.push_back({e.sim_s, e.what, "info"});
  for (const auto& e : tr.events) {
    if (e.kind == "loss_detected") h.marks.push_back({e.t_s, "detected: " + e.text, "detection"});
    if (e.kind == "switched_to_failed" || e.kind == "switched_to_healthy" || e.kind == "no_static_hover")
      h.marks.push_back({e.t_s, e.kind, "info"});
  }
  if (std::isfinite(fig.recovery.recovered_at_s))
    h.marks.push_back({fig.recovery.recovered_at_s, "static hover recovered", "recovery"});
  for (const auto& e : tr.events) h.events.push_back(event_line(e));
}

HtmlReport html_report(const config::RunConfig& rc, const core::Airframe& airframe, const launch::SessionResult& session,
                       const Trace& tr, const Figures& fig) {
  HtmlReport h;
  h.title = "Drill " + rc.drill + ": " + fig.verdict.verdict;
  h.verdict = fig.verdict.verdict;
  h.summary = html_summary(rc, airframe, session, fig);
  add_plots(tr, airframe.n_rotors(), h);
  add_marks_and_events(rc, session, tr, fig, h);
  return h;
}

// For each state from `first` on: the median of `v` over the states from `first` on whose
// time is within width_s / 2 of its own (the upper one of the two middle values of an even
// count; fewer states at the ends of the run).
std::vector<double> centred_median(const std::vector<double>& t_s, const std::vector<double>& v, std::size_t first,
                                   double width_s) {
  std::vector<double> out, window;
  std::size_t lo = first, hi = first;
  for (std::size_t k = first; k < t_s.size(); ++k) {
    while (t_s[lo] < t_s[k] - width_s / 2) ++lo;
    while (hi < t_s.size() && t_s[hi] <= t_s[k] + width_s / 2) ++hi;
    window.assign(v.begin() + static_cast<std::ptrdiff_t>(lo), v.begin() + static_cast<std::ptrdiff_t>(hi));
    const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
    std::nth_element(window.begin(), mid, window.end());
    out.push_back(*mid);
  }
  return out;
}

}  // namespace

Recovery find_recovery(const std::vector<double>& t_s, const std::vector<double>& e_p_m, const std::vector<double>& rate_radps,
                       double fault_s) {
  Recovery r;
  const std::size_t first = static_cast<std::size_t>(std::lower_bound(t_s.begin(), t_s.end(), fault_s) - t_s.begin());
  for (std::size_t k = first; k < t_s.size(); ++k) {
    if (e_p_m[k] > r.peak_position_error_m) {
      r.peak_position_error_m = e_p_m[k];
      r.peak_at_s = t_s[k];
    }
  }
  const std::vector<double> e_p_median = centred_median(t_s, e_p_m, first, kRecoveredMedianS);
  const std::vector<double> rate_median = centred_median(t_s, rate_radps, first, kRecoveredMedianS);
  double ok_since = kNaN;
  for (std::size_t k = first; k < t_s.size(); ++k) {
    const bool ok = e_p_median[k - first] < kRecoveredPositionErrorM && rate_median[k - first] < kRecoveredAngularRateRadps;
    if (!ok) {
      ok_since = kNaN;
      r.recovered_at_s = kNaN;
    } else if (!std::isfinite(ok_since)) {
      ok_since = t_s[k];
    }
    if (ok && !std::isfinite(r.recovered_at_s) && t_s[k] - ok_since >= kRecoveredHoldS) r.recovered_at_s = ok_since;
  }
  return r;
}

DetectionReport controller_detection(const std::vector<StatusSample>& status, double loss_event_s, double fault_s) {
  if (!status.empty()) {
    for (const StatusSample& s : status) {
      if (s.t_s >= fault_s - 1e-9 && s.failed_mask != 0) return {s.t_s, "controller_status"};
    }
    return {kNaN, "controller_status"};
  }
  if (std::isfinite(loss_event_s)) return {loss_event_s, "run_event"};
  return {kNaN, "not reported"};
}

Verdict drill_verdict(const DrillOutcome& o) {
  if (!o.intruder.empty()) return {"lost", "a topic written by a participant that does not own it: " + o.intruder};
  const bool completed = o.exit_reason == "completed";
  if (o.on_ground || !o.flew || !(o.final_position_error_m < 1.0) || !completed) {
    return {"lost", o.on_ground  ? "on the ground"
                    : !completed ? "run ended: " + o.exit_reason + o.stopped_because
                                 : "position error " + fmt("%.2f", o.final_position_error_m) + " m"};
  }
  if (o.no_static_hover) return {"lost", "the remaining rotors cannot hover statically"};
  if (std::isfinite(o.recovered_at_s))
    return {"recovered", "static hover within " + fmt("%.2f", o.recovered_at_s - o.fault_s) + " s"};
  return {"degraded",
          "airborne, but static hover not held for 2 s (final error " + fmt("%.3f", o.final_position_error_m) + " m)"};
}

nlohmann::json write_drill_report(const config::RunConfig& rc, const config::AirframeFile& af,
                                  const launch::SessionResult& session) {
  const core::Airframe& airframe = af.airframe;
  nlohmann::json log_info;
  const Trace tr = read_trace(rc, airframe.n_rotors(), log_info);
  Figures fig;
  fig.fault = first_fault(rc, session);
  fig.t0 = std::isfinite(fig.fault.t_s) ? fig.fault.t_s : 0.0;
  fig.detection = find_detection(tr.events, fig.t0);
  apply_detection_report(tr, std::isfinite(fig.fault.t_s), fig);
  fig.recovery = find_recovery(tr.t, tr.e_p, tr.rate, fig.t0);
  const nlohmann::json plant = read_json_file(rc.run_dir + "/plant_stats.json");
  fig.on_ground = plant.value("on_ground", false) || (!tr.z.empty() && tr.z.back() <= rc.ground_z_m + 0.05);
  DrillOutcome outcome;
  outcome.exit_reason = session.exit_reason;
  outcome.stopped_because = fig.detection.stopped_because;
  outcome.flew = !tr.t.empty();
  outcome.on_ground = fig.on_ground;
  outcome.final_position_error_m = tr.t.empty() ? kNaN : tr.e_p.back();
  outcome.no_static_hover = fig.detection.no_static_hover;
  outcome.fault_s = fig.t0;
  outcome.recovered_at_s = fig.recovery.recovered_at_s;
  outcome.intruder = fig.detection.intruder;
  fig.verdict = drill_verdict(outcome);

  const nlohmann::json r = report_json(rc, airframe, session, tr, fig, log_info);
  std::ofstream(rc.run_dir + "/report.html") << render_html(html_report(rc, airframe, session, tr, fig));
  std::ofstream(rc.run_dir + "/report.json") << r.dump(2) << "\n";
  return r;
}

std::string drill_report_text(const nlohmann::json& r) {
  std::ostringstream o;
  auto num = [&](const char* key, const char* f) {
    return r.contains(key) && r[key].is_number() ? fmt(f, r[key].get<double>()) : std::string("-");
  };
  o << "drill " << r.value("drill", "") << ": " << r["verdict"].get<std::string>() << " ("
    << r["verdict_reason"].get<std::string>() << ")\n";
  o << "  fault               " << r.value("fault", "none")
    << (r["fault_time_s"].is_number() ? " at " + num("fault_time_s", "%.3f") + " s" : "") << "\n";
  o << "  detection latency   " << num("detection_latency_s", "%.3f") << " s"
    << (r.value("detection", "").empty() ? "" : "  (" + r["detection"].get<std::string>() + ")") << "\n";
  o << "  peak position error " << num("peak_position_error_m", "%.3f") << " m, " << num("peak_after_fault_s", "%.2f")
    << " s after the fault\n";
  o << "  recovery time       " << num("recovery_time_s", "%.2f") << " s (|e_p| < 0.1 m and |omega| < 0.05 rad/s, 50 ms medians, held 2 s)\n";
  if (r.contains("final_rpy_deg")) {
    const auto& a = r["final_rpy_deg"];
    o << "  final attitude      roll " << fmt("%.1f", a[0].get<double>()) << ", pitch " << fmt("%.1f", a[1].get<double>())
      << ", yaw " << fmt("%.1f", a[2].get<double>()) << " deg; position error " << num("final_position_error_m", "%.3f")
      << " m\n";
  }
  o << "  rotor speeds        ";
  for (const auto& w : r["final_rotor_speeds_radps"]) o << (w.is_number() ? fmt("%.0f ", w.get<double>()) : std::string("- "));
  o << "rad/s\n  energy per motor    ";
  for (const auto& e : r["energy_J_per_motor"]) o << fmt("%.0f ", e.get<double>());
  o << "J\n";
  if (r["can_vehicle_bus_load_per_sim_s"].is_number()) {
    o << "  CAN bus load        vehicle " << fmt("%.1f", 100 * r["can_vehicle_bus_load_per_sim_s"].get<double>())
      << " % of 1 Mbit/s per simulated s; whole bus "
      << (r["can_bus_load_per_wall_s"].is_number() ? fmt("%.1f", 100 * r["can_bus_load_per_wall_s"].get<double>())
                                                   : std::string("-"))
      << " % per wall s\n";
  }
  return o.str();
}

}  // namespace hil::postrun
