#include "hil/postrun/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ControllerStatusPubSubTypes.h"
#include "RunEventPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::postrun {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Real time is held when the plant (the clock) finished at most 5 % of its ticks late and
// none by more than 50 ms (25 control periods at 500 Hz), and (SIL) at most 5 % of its ticks
// had no answer yet to the previous tick's measurement, and (HIL) the CAN bridge put at least
// 95 % of the controller's commands on the bus (the rest it superseded by a newer one while
// it was behind). A busy 2-core machine holds that (a hover there: 2 % late, worst 2.3 ms);
// CPU hogs beside the run do not, nor the vcan sandbox: with only the CAN segment inside it
// the host's plant keeps its ticks, but the bridge superseded 25-31 % of the commands in 1 s
// hovers (and the ESCs' Status came at 40 % of its rate). README "Real time".
constexpr double kMaxLateTickFraction = 0.05;
constexpr double kMaxLateMs = 50.0;

nlohmann::json realtime_verdict(const config::RunConfig& rc, const nlohmann::json& plant, const nlohmann::json& ctl,
                                const nlohmann::json& bridge, double sim_s) {
  const double ticks = std::max(1.0, sim_s * rc.control_rate_hz);
  const double misses = plant.value("deadline_misses", 0.0), late_ms = plant.value("max_late_ms", 0.0);
  const double late_commands = plant.value("late_commands", 0.0);
  const double superseded = bridge.value("superseded_commands", 0.0);
  nlohmann::json r = {{"ticks", ticks},
                      {"deadline_misses", misses},
                      {"deadline_miss_fraction", misses / ticks},
                      {"max_late_ms", late_ms},
                      {"late_commands", late_commands},
                      {"controller_deadline_misses", ctl.value("deadline_misses", 0.0)},
                      {"late_commands_in_drill_outages", plant.value("late_commands_in_drill_outages", 0.0)},
                      {"deadline_misses_in_drill_outages", plant.value("deadline_misses_in_drill_outages", 0.0)},
                      {"tolerance", {{"max_late_tick_fraction", kMaxLateTickFraction}, {"max_late_ms", kMaxLateMs}}},
                      {"override", rc.realtime_override}};
  if (rc.wiring == config::Wiring::kHil) r["superseded_commands"] = superseded;
  std::string why;
  if (!plant.contains("deadline_misses")) {
    why = "the plant reported no deadline figures";
  } else if (misses / ticks > kMaxLateTickFraction || late_ms > kMaxLateMs) {
    why = fmt("%.0f", misses) + " of " + fmt("%.0f", ticks) + " plant ticks late (" + fmt("%.1f", 100.0 * misses / ticks) +
          " %, tolerance " + fmt("%.0f", 100.0 * kMaxLateTickFraction) + " %), worst by " + fmt("%.1f", late_ms) +
          " ms (tolerance " + fmt("%.0f", kMaxLateMs) + " ms)";
  } else if (late_commands / ticks > kMaxLateTickFraction) {
    why = fmt("%.0f", late_commands) + " of " + fmt("%.0f", ticks) +
          " ticks without the controller's answer to the previous one (" + fmt("%.1f", 100.0 * late_commands / ticks) + " %)";
  } else if (superseded / ticks > kMaxLateTickFraction) {
    why = fmt("%.0f", superseded) + " of " + fmt("%.0f", ticks) +
          " rotor commands superseded in the CAN bridge before they reached the bus (" +
          fmt("%.1f", 100.0 * superseded / ticks) + " %, tolerance " + fmt("%.0f", 100.0 * kMaxLateTickFraction) + " %)";
  }
  r["held"] = why.empty();
  r["why"] = why;
  return r;
}

namespace {

// What the run log says about the flight: the last vehicle state, Psi, saturation, the
// number of samples per topic.
struct LogFigures {
  bool have_state = false, have_status = false;
  msg::VehicleState last_state;
  double max_psi = 0.0, psi0 = 0.0, final_psi = 0.0, max_pos_err_m = 0.0;
  std::uint64_t saturated_ticks = 0, scaled_ticks = 0, status_count = 0;
  std::map<std::string, std::uint64_t> counts;  // samples per topic
  nlohmann::json log;                           // summary.json's "log"
  std::string stopped_because;                  // "node: kind: text" of the first event that ends a run
};

void take_status(const msg::ControllerStatus& status, LogFigures& f) {
  if (!f.have_status) f.psi0 = status.psi();
  f.have_status = true;
  f.max_psi = std::max(f.max_psi, status.psi());
  f.final_psi = status.psi();
  ++f.status_count;
  f.saturated_ticks += status.saturated_rotors_mask() != 0 ? 1 : 0;
  f.scaled_ticks += status.moment_scaled() ? 1 : 0;
}

LogFigures read_log_figures(const config::RunConfig& rc) {
  LogFigures f;
  const std::string log_path = rc.run_dir + "/run.hlog";
  if (!rc.ground_station) {
    f.log = {{"path", nullptr}, {"note", "run without ground station: no run log"}};
    return f;
  }
  msg::VehicleStatePubSubType state_type;
  msg::ControllerStatusPubSubType status_type;
  msg::VehicleState state;
  msg::ControllerStatus status;
  msg::RunEventPubSubType event_type;
  msg::RunEvent event;
  std::map<std::uint16_t, std::string> topic_of;
  try {
    logs::RunLogReader reader;
    reader.open(log_path);
    logs::Record rec;
    while (reader.next(rec)) {
      if (const auto* sch = std::get_if<logs::SchemaRecord>(&rec.body)) {
        topic_of[sch->topic_id] = sch->topic_name;
      } else if (const auto* d = std::get_if<logs::DataRecord>(&rec.body)) {
        const std::string& topic = topic_of[d->topic_id];
        ++f.counts[topic];
        if (topic == "hil/vehicle_state" && logs::deserialize_sample(state_type, d->payload, state)) {
          f.last_state = state;
          f.have_state = true;
          const Eigen::Vector3d p(state.p_W_m().data());
          f.max_pos_err_m = std::max(f.max_pos_err_m, (p - rc.p_ref_W_m).norm());
        } else if (topic == "hil/controller_status" && logs::deserialize_sample(status_type, d->payload, status) &&
                   status.measurement_valid()) {
          take_status(status, f);
        } else if (topic == "hil/run_event" && f.stopped_because.empty() &&
                   logs::deserialize_sample(event_type, d->payload, event) &&
                   (event.kind() == "peer_silent" || event.kind() == "intruder")) {
          f.stopped_because = std::string(event.node()) + ": " + std::string(event.kind()) + ": " + std::string(event.text());
        }
      }
    }
    f.log = {{"path", log_path},
             {"clean_close", reader.stats().index_present},
             {"damaged_regions", reader.stats().damaged_region_count},
             {"samples", f.counts}};
  } catch (const std::exception& e) {
    f.log = {{"path", log_path}, {"error", e.what()}};
  }
  return f;
}

void add_final_state(const config::RunConfig& rc, const LogFigures& f, nlohmann::json& s) {
  if (!f.have_state) {
    s["final_position_error_m"] = nullptr;
    s["final_speed_mps"] = nullptr;
    s["sim_s"] = 0.0;
    return;
  }
  const msg::VehicleState& last = f.last_state;
  const Eigen::Vector3d p(last.p_W_m().data()), v(last.v_W_mps().data());
  s["final_position_W_m"] = {p.x(), p.y(), p.z()};
  s["final_position_error_m"] = (p - rc.p_ref_W_m).norm();
  s["final_speed_mps"] = v.norm();
  s["final_angular_rate_radps"] = Eigen::Vector3d(last.omega_B_radps().data()).norm();
  s["max_position_error_m"] = f.max_pos_err_m;
  const Eigen::Quaterniond q(last.q_WB()[0], last.q_WB()[1], last.q_WB()[2], last.q_WB()[3]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();  // R = Rz(yaw) Ry(pitch) Rx(roll)
  constexpr double kToDeg = 180.0 / M_PI;
  s["final_rpy_deg"] = {std::atan2(R(2, 1), R(2, 2)) * kToDeg, -std::asin(std::clamp(R(2, 0), -1.0, 1.0)) * kToDeg,
                        std::atan2(R(1, 0), R(0, 0)) * kToDeg};
  // Angle between the final attitude and the reference attitude R_r.
  s["final_attitude_error_to_reference_deg"] = rc.q_ref_WR.angularDistance(q.normalized()) * 180.0 / M_PI;
  s["sim_s"] = 1e-9 * static_cast<double>(last.sim_time_ns());
}

void add_control_figures(const LogFigures& f, nlohmann::json& s) {
  const auto or_null = [&](double v) { return f.have_status ? nlohmann::json(v) : nlohmann::json(nullptr); };
  s["max_psi"] = or_null(f.max_psi);
  s["initial_psi"] = or_null(f.psi0);
  s["final_psi"] = or_null(f.final_psi);
  const auto share = [&](std::uint64_t ticks) {
    return f.status_count ? static_cast<double>(ticks) / static_cast<double>(f.status_count) : 0.0;
  };
  s["saturated_fraction"] = share(f.saturated_ticks);
  s["moment_scaled_fraction"] = share(f.scaled_ticks);
}

// Time and CPU from the node stats; in real time the control period's jitter; in HIL the bus.
void add_node_stats(const config::RunConfig& rc, bool have_state, const nlohmann::json& plant, const nlohmann::json& ctl,
                    double launcher_wall_s, nlohmann::json& s) {
  if (!have_state) s["sim_s"] = plant.value("sim_s", 0.0);  // e.g. a run without recorder
  s["wall_s"] = plant.value("wall_s", launcher_wall_s);
  s["launcher_wall_s"] = launcher_wall_s;
  const double wall = s["wall_s"].get<double>();
  s["realtime_factor"] = wall > 0 ? s["sim_s"].get<double>() / wall : 0.0;
  s["plant_cpu_us_per_tick"] = plant.value("cpu_us_per_tick", 0.0);
  s["controller_cpu_us_per_cycle"] = ctl.value("cpu_us_per_cycle_mean", 0.0);
  // The recorder (the ground station process, all its threads) per control tick.
  const nlohmann::json gs = read_json_file(rc.run_dir + "/ground_station_stats.json");
  const double ticks = s["sim_s"].get<double>() * rc.control_rate_hz;
  s["ground_station_cpu_us_per_tick"] = ticks > 0 ? 1e6 * gs.value("cpu_s", 0.0) / ticks : 0.0;
  if (rc.time_mode == config::TimeMode::kRealtime) {
    s["control_period_jitter_us"] = {{"p50", ctl.value("period_us_p50", 0.0)},
                                     {"p99", ctl.value("period_us_p99", 0.0)},
                                     {"max", ctl.value("period_us_max", 0.0)},
                                     {"nominal", 1e6 / rc.control_rate_hz}};
  }
  if (rc.wiring == config::Wiring::kHil) {
    // Bus load (docs/dronecan.md "Bus load"): the vehicle's own traffic per simulated second,
    // every frame on the bus per wall second; frames the run log lacks.
    const nlohmann::json b = read_json_file(rc.run_dir + "/bridge_stats.json");
    s["can_vehicle_bus_load_per_sim_s"] = b.value("vehicle_bus_load_per_sim_s", 0.0);
    s["can_bus_load_per_wall_s"] = b.value("bus_load_per_wall_s", 0.0);
    s["can_frames_not_recorded"] = b.value("frames_not_recorded", 0);
    s["can"] = b;
  }
}

// What the nodes published against what the run log kept, topic by topic (summary.json's
// "log_kept"); `incomplete` names the first topic the log lost most of.
nlohmann::json log_kept(const LogFigures& f, const nlohmann::json& plant, const nlohmann::json& ctl, std::string& incomplete) {
  nlohmann::json kept = nlohmann::json::object();
  for (const nlohmann::json* stats : {&plant, &ctl}) {
    if (!stats->contains("published")) continue;
    for (const auto& [topic, published] : (*stats)["published"].items()) {
      const std::uint64_t n = published.get<std::uint64_t>(), logged = f.counts.count(topic) ? f.counts.at(topic) : 0;
      kept[topic] = {{"published", n}, {"logged", logged}, {"lost", n > logged ? n - logged : 0}};
      if (n > 0 && 2 * logged < n && incomplete.empty()) {
        incomplete = "log incomplete: " + topic + " " + std::to_string(logged) + " of " + std::to_string(n) + " samples recorded";
      }
    }
  }
  return kept;
}

}  // namespace

nlohmann::json summarize_run(const config::RunConfig& rc, const std::string& exit_reason, double launcher_wall_s) {
  nlohmann::json s;
  s["airframe"] = std::filesystem::path(rc.airframe_path).stem().string();
  s["manoeuvre"] = rc.manoeuvre;
  s["time_mode"] = config::to_string(rc.time_mode);
  s["wiring"] = config::to_string(rc.wiring);
  s["seed"] = rc.seed;
  s["exit_reason"] = exit_reason;
  s["reference_p_W_m"] = {rc.p_ref_W_m.x(), rc.p_ref_W_m.y(), rc.p_ref_W_m.z()};
  const LogFigures f = read_log_figures(rc);
  s["log"] = f.log;
  add_final_state(rc, f, s);
  add_control_figures(f, s);
  const nlohmann::json plant = read_json_file(rc.run_dir + "/plant_stats.json");
  const nlohmann::json ctl = read_json_file(rc.run_dir + "/controller_stats.json");
  add_node_stats(rc, f.have_state, plant, ctl, launcher_wall_s, s);
  std::string incomplete;
  s["log_kept"] =
      rc.ground_station && s["log"].contains("samples") ? log_kept(f, plant, ctl, incomplete) : nlohmann::json::object();
  if (rc.time_mode == config::TimeMode::kRealtime) {
    s["realtime"] = realtime_verdict(rc, plant, ctl, s.value("can", nlohmann::json::object()), s["sim_s"].get<double>());
  }
  // A run that did not hold real time, or whose log lost most of a topic, is not "completed".
  if (exit_reason == "completed") {
    if (s.contains("realtime") && !s["realtime"]["held"].get<bool>()) {
      s["exit_reason"] = "real time not held: " + s["realtime"]["why"].get<std::string>();
    } else if (!incomplete.empty()) {
      s["exit_reason"] = incomplete;
    }
  }
  s["converged"] = f.have_state && s["final_position_error_m"].get<double>() < 0.1 && s["final_speed_mps"].get<double>() < 0.05;
  if (!f.stopped_because.empty()) s["stopped_because"] = f.stopped_because;
  return s;
}

std::string summary_text(const nlohmann::json& s) {
  std::ostringstream o;
  auto num = [&](const char* key, const char* f) {
    return s.contains(key) && s[key].is_number() ? fmt(f, s[key].get<double>()) : std::string("-");
  };
  o << "run " << s["exit_reason"].get<std::string>() << ": " << s["airframe"].get<std::string>() << ", "
    << s["manoeuvre"].get<std::string>() << ", " << s["time_mode"].get<std::string>() << "\n";
  if (s.contains("stopped_because")) o << "  stopped because " << s["stopped_because"].get<std::string>() << "\n";
  o << "  final position error " << num("final_position_error_m", "%.4f") << " m, speed " << num("final_speed_mps", "%.4f")
    << " m/s, converged: " << (s.value("converged", false) ? "yes" : "no") << "\n";
  o << "  attitude error function Psi: initial " << num("initial_psi", "%.3f") << ", max " << num("max_psi", "%.3f") << ", final "
    << num("final_psi", "%.2e") << "\n";
  o << "  saturated " << fmt("%.1f", 100.0 * s.value("saturated_fraction", 0.0)) << " % of the control ticks\n";
  if (s.contains("can_vehicle_bus_load_per_sim_s")) {
    o << "  CAN bus load (of 1 Mbit/s): vehicle " << fmt("%.1f", 100.0 * s["can_vehicle_bus_load_per_sim_s"].get<double>())
      << " % per simulated s (" << fmt("%.0f", s["can"].value("vehicle_frames_per_sim_s", 0.0)) << " frames/s), whole bus "
      << fmt("%.1f", 100.0 * s["can_bus_load_per_wall_s"].get<double>()) << " % per wall s\n";
    if (s.value("can_frames_not_recorded", 0) > 0) {
      o << "  CAN frames NOT in the run log: " << s["can_frames_not_recorded"].get<std::uint64_t>() << " (see hil log info)\n";
    }
  }
  o << "  " << num("sim_s", "%.2f") << " s simulated in " << num("wall_s", "%.2f") << " s: real-time factor "
    << num("realtime_factor", "%.2f") << "\n";
  if (s.contains("realtime")) {
    const auto& r = s["realtime"];
    o << "  real time " << (r["held"].get<bool>() ? "held" : "NOT HELD: " + r["why"].get<std::string>()) << " ("
      << fmt("%.0f", r["deadline_misses"].get<double>()) << " late plant ticks, worst "
      << fmt("%.1f", r["max_late_ms"].get<double>()) << " ms; " << fmt("%.0f", r["late_commands"].get<double>())
      << " late commands; " << fmt("%.0f", r["controller_deadline_misses"].get<double>()) << " skipped control cycles"
      << (r["override"].get<bool>() ? "; run with --realtime-anyway" : "") << ")\n";
  }
  for (const auto& [topic, k] : s["log_kept"].items()) {
    if (k["lost"].get<std::uint64_t>() > 0) {
      o << "  run log lacks " << k["lost"].get<std::uint64_t>() << " of " << k["published"].get<std::uint64_t>() << " samples of "
        << topic << "\n";
    }
  }
  if (s.contains("control_period_jitter_us")) {
    const auto& j = s["control_period_jitter_us"];
    o << "  control period p50 " << fmt("%.0f", j["p50"].get<double>()) << " us, p99 " << fmt("%.0f", j["p99"].get<double>())
      << " us, max " << fmt("%.0f", j["max"].get<double>()) << " us (nominal " << fmt("%.0f", j["nominal"].get<double>())
      << ")\n";
  }
  return o.str();
}

}  // namespace hil::postrun
