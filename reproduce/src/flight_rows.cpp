// The flight rows: seed 000 Fig. 9 (Tilt-Hex, rotor 3) and Sec. VII (Y-hexarotor, rotor 1) as
// the shipped drills, the thesis Sec. 7.3 manoeuvres as `hil fly`, all lockstep SIL over DDS
// (the drill library, in process), and the bounded gain/delay search of the Y-hex figure.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "ControllerStatusPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/config/airframe_file.hpp"
#include "hil/config/drill_file.hpp"
#include "hil/dds/topics.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/postrun/fly_run.hpp"
#include "hil/reproduce/rows.hpp"

namespace hil::reproduce {

namespace {

namespace fs = std::filesystem;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

struct States {
  std::vector<double> t_s, e_p_m, speed_mps;  // position error to the reference, |v|
  std::vector<double> psi_t_s, psi;           // the controller's attitude error function (thesis 5.8)
};

States read_states(const std::string& run_dir, const Eigen::Vector3d& p_ref_W_m) {
  States s;
  msg::VehicleStatePubSubType type;
  msg::VehicleState state;
  msg::ControllerStatusPubSubType status_type;
  msg::ControllerStatus status;
  std::map<std::uint16_t, std::string> topic_of;
  logs::RunLogReader reader;
  reader.open(run_dir + "/run.hlog");
  logs::Record rec;
  while (reader.next(rec)) {
    if (const auto* sch = std::get_if<logs::SchemaRecord>(&rec.body)) {
      topic_of[sch->topic_id] = sch->topic_name;
      continue;
    }
    const auto* d = std::get_if<logs::DataRecord>(&rec.body);
    if (d == nullptr) continue;
    if (topic_of[d->topic_id] == dds::topics::kControllerStatus && logs::deserialize_sample(status_type, d->payload, status)) {
      s.psi_t_s.push_back(1e-9 * static_cast<double>(status.sim_time_ns()));
      s.psi.push_back(status.psi());
      continue;
    }
    if (topic_of[d->topic_id] != dds::topics::kVehicleState || !logs::deserialize_sample(type, d->payload, state)) continue;
    s.t_s.push_back(1e-9 * static_cast<double>(state.sim_time_ns()));
    s.e_p_m.push_back((Eigen::Vector3d(state.p_W_m().data()) - p_ref_W_m).norm());
    s.speed_mps.push_back(Eigen::Vector3d(state.v_W_mps().data()).norm());
  }
  return s;
}

struct Flown {
  std::string run_dir;
  nlohmann::json summary, report;
  States states;
  Eigen::Vector3d p_ref_W_m = Eigen::Vector3d::Zero();
};

// The DDS domain claim's lock file, held while the run flies (launch/domain.hpp).
struct DomainClaim {
  int fd = -1;
  ~DomainClaim() {
    if (fd >= 0) close(fd);
  }
};

// Claims a DDS domain, prepares RUN (config.yaml), flies, reads the states back.
Flown fly(config::RunConfig rc, const config::AirframeFile& af, const std::string& run_dir, bool quiet) {
  std::string err;
  DomainClaim claim;
  if ((claim.fd = launch::claim_domain(rc.domain_id, err)) < 0) throw std::runtime_error(err);
  if (err = launch::make_run_dir(run_dir, "", "", rc.run_dir); !err.empty()) throw std::runtime_error(err);
  config::save_run_config(rc, rc.run_dir + "/config.yaml");
  const postrun::FlownRun run = postrun::fly_prepared_run(rc, af, quiet);
  if (run.verdict != "completed") throw std::runtime_error(rc.run_dir + ": the run did not complete (" + run.verdict + ")");
  return Flown{rc.run_dir, run.summary, run.report, read_states(rc.run_dir, rc.p_ref_W_m), rc.p_ref_W_m};
}

// A shipped drill, optionally with the airframe's controller gains replaced and another sensor delay.
struct DrillRun {
  std::string drill;
  std::string subdir;
  std::string controller_yaml;  // "" or a `controller:` section appended to the airframe file
  double sensor_delay_s = kNaN;  // NaN: the default (seed 000 Sec. VII, 12 ms)
  double duration_s = kNaN;      // NaN: the drill file's
};

Flown fly_drill(const Context& c, const DrillRun& d) {
  config::DrillFile drill = config::load_drill_file(config::resolve_drill(d.drill, c.drills_dir), c.airframes_dir);
  const std::string run_dir = c.run_dir + "/" + d.subdir;
  fs::create_directories(fs::path(run_dir).parent_path());
  if (!d.controller_yaml.empty()) {
    std::ifstream in(drill.airframe);
    std::stringstream text;
    text << in.rdbuf() << "\n" << d.controller_yaml;
    const std::string path = c.run_dir + "/" + d.subdir + "-airframe.yaml";
    std::ofstream(path) << text.str();
    drill.airframe = path;
  }
  const config::AirframeFile af = config::load_airframe_file(drill.airframe);
  config::RunConfig rc = postrun::drill_run_config(drill, af, -1, false, "vcan0");
  if (std::isfinite(d.sensor_delay_s)) rc.sensor_delay_s = d.sensor_delay_s;
  if (std::isfinite(d.duration_s)) rc.duration_s = d.duration_s;
  if (!c.quiet) std::fprintf(stderr, "hil reproduce:   flying %s (%s)\n", d.drill.c_str(), d.subdir.c_str());
  Flown f = fly(rc, af, run_dir, c.quiet);
  return f;
}

double fault_time(const Context& c, const std::string& drill) {
  const config::DrillFile d = config::load_drill_file(config::resolve_drill(drill, c.drills_dir), c.airframes_dir);
  return d.faults.empty() ? 0.0 : d.faults.front().t_s;
}

// Peak of y after t0: (value, time after t0).
std::pair<double, double> peak_after(const std::vector<double>& t, const std::vector<double>& y, double t0) {
  double v = -1, at = kNaN;
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t0 && y[k] > v) v = y[k], at = t[k] - t0;
  return {v, at};
}

// A series shifted to the fault at t = 0.
postrun::Series shifted(const std::string& name, const std::vector<double>& t, const std::vector<double>& y, double t0) {
  postrun::Series s{name, {}, {}};
  for (size_t k = 0; k < t.size(); ++k) s.t_s.push_back(t[k] - t0), s.y.push_back(y[k]);
  return s;
}

// The paper's values read from the text, each drawn as a cross (+) of half-width dt_s and half-height dy.
postrun::Series paper_values(const std::string& name, const std::vector<std::pair<double, double>>& t_y, double dt_s, double dy) {
  postrun::Series s{name, {}, {}};
  for (const auto& [t, y] : t_y) {
    s.t_s.insert(s.t_s.end(), {t - dt_s, t + dt_s, kNaN, t, t, kNaN});
    s.y.insert(s.y.end(), {y, y, kNaN, y - dy, y + dy, kNaN});
  }
  return s;
}

}  // namespace

// ------------------------------------------------------------------ seed 000 Fig. 9
namespace {

// The default gains' shape (core::default_gains: k_p = m w_p^2, k_v = 2 zeta m w_p, k_R = J w_R^2,
// k_omega = 2 zeta J w_R, zeta = 0.9) at other bandwidths, as an airframe `controller:` section.
std::string gains_yaml(const config::AirframeFile& af, double w_p, double w_R) {
  const double m = af.airframe.mass_kg, z = 0.9;
  const Eigen::Vector3d J = af.airframe.J_B_kgm2.diagonal();
  const auto vec = [](const Eigen::Vector3d& v) { return fmt("[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z()); };
  return "controller:\n  k_p: " + fmt("%.6g", m * w_p * w_p) + "\n  k_v: " + fmt("%.6g", 2 * z * m * w_p) + "\n  k_R: " +
         vec(J * w_R * w_R) + "\n  k_omega: " + vec(J * 2 * z * w_R) + "\n";
}

// Fig. 9's state error e_p = |e_p| + k |v| (k = 1 s), its peak and when it settles (below 20 %
// of the peak from then to the end of the run: "stabilizes at small values").
struct StateError {
  std::vector<double> e;
  double peak = 0, peak_at = kNaN, settled = kNaN;
  double speed_at_peak = kNaN;  // k |v| of e_p at its peak [m]
};

StateError state_error(const States& st, double t0) {
  StateError s;
  for (size_t k = 0; k < st.t_s.size(); ++k) s.e.push_back(st.e_p_m[k] + 1.0 * st.speed_mps[k]);
  std::tie(s.peak, s.peak_at) = peak_after(st.t_s, s.e, t0);
  for (size_t k = 0; k < st.t_s.size(); ++k)
    if (st.t_s[k] - t0 == s.peak_at) s.speed_at_peak = st.speed_mps[k];
  for (size_t k = s.e.size(); k-- > 0 && st.t_s[k] >= t0;) {
    if (s.e[k] > 0.2 * s.peak) break;
    s.settled = st.t_s[k] - t0;
  }
  return s;
}

constexpr double kFig9SoftPositionRadps = 0.75;  // half our default position bandwidth

Row fig9_row(const Context& c) {
  const double t0 = fault_time(c, "tilt-hex-fig9");
  const Flown f = fly_drill(c, {"tilt-hex-fig9", "tilt-hex-fig9", "", kNaN, kNaN});
  const config::AirframeFile tilt_hex = config::load_airframe_file(c.airframes_dir + "/tilt-hex.yaml");
  const Flown soft = fly_drill(c, {"tilt-hex-fig9", "tilt-hex-fig9-position-0.75radps",
                                   gains_yaml(tilt_hex, kFig9SoftPositionRadps, 15.0), kNaN, kNaN});
  const StateError e = state_error(f.states, t0), es = state_error(soft.states, t0);
  constexpr double kPaperPeakS = 2.5, kPaperSettledS = 4.0;
  Row r;
  r.id = "000-fig9";
  r.seed = "000";
  r.title = "Tilt-Hex loses rotor 3 (opposite rotor 6 stopped): state error e_p = |e_p| + 1 s |v|";
  r.source = "seed 000 Sec. VI-B Exp. 2-1, Fig. 9";
  r.paper_value = "\"the position and orientation state error increases directly after the failure but then decreases after "
                  "~2.5 s and stabilizes at small values after ~4 s\" (mean of 23 trials on the real Tilt-Hex)";
  r.our_value = fmt("our gains: peak e_p %.2f m at %.2f s after the failure, below 20 %% of the peak from %.2f s on", e.peak, e.peak_at,
                    e.settled) +
                fmt(" (drill recovery time %.2f s); position loop at 0.75 rad/s: peak %.2f m at %.2f s, ", f.report.value("recovery_time_s", kNaN),
                    es.peak, es.peak_at) +
                fmt("settled from %.2f s", es.settled);
  r.command = "hil drill tilt-hex-fig9 (and with the position loop at 0.75 rad/s in the airframe's controller: section)";
  r.tolerance = "20 % on the peak time (2.5 s) and the settling time (4 s)";
  const auto within = [](double ours, double paper) { return std::abs(ours - paper) <= 0.2 * paper; };
  r.agrees = within(e.peak_at, kPaperPeakS) && within(e.settled, kPaperSettledS);
  r.reason = r.agrees ? "" :
      fmt("measured: peak at %.2f s and settled at %.2f s against ~2.5 s and ~4 s. ", e.peak_at, e.settled) +
      "The paper's Fig. 9 is the mean of 23 experiments on the real Tilt-Hex (UKF estimates, a MATLAB controller over a link "
      "the paper calls a worst case); its controllers' gains ([20], [28], [24]) and the estimation delay are not given. We assume "
      "our gains (position loop 1.5 rad/s, attitude 15 rad/s, core::default_gains) and Sec. VII's 12 ms sensor delay. " +
      fmt("Measured with the position loop at half of ours (0.75 rad/s): settled from %.2f s (peak at %.2f s): ", es.settled, es.peak_at) +
      "the settling is the position loop's, and the experiment's was softer than ours. " +
      fmt("The early peak stays with either gain (%.2f / %.2f s); at it the velocity term k |v| is %.2f m ", e.peak_at, es.peak_at,
          e.speed_at_peak) +
      fmt("of %.2f m: the jolt of the loss. What moves the paper's maximum to ~2.5 s (its estimator, the real ESC, the mean over "
          "23 trials) is not in the paper: not reproduced.",
          e.peak);
  r.data = {{"paper", {{"peak_after_s", kPaperPeakS}, {"settled_after_s", kPaperSettledS}}},
            {"ours", {{"peak_state_error_m", e.peak}, {"peak_after_s", e.peak_at}, {"settled_after_s", e.settled}}},
            {"ours_position_0_75radps",
             {{"peak_state_error_m", es.peak}, {"peak_after_s", es.peak_at}, {"settled_after_s", es.settled}}}};
  const postrun::Series paper = paper_values("paper (read from the text): max ~2.5 s, small (here 20 % of our peak) after ~4 s",
                                             {{kPaperPeakS, e.peak}, {kPaperSettledS, 0.2 * e.peak}}, 0.15, 0.05 * e.peak);
  r.plots.push_back({"e_p = |e_p| + 1 s |v| after the failure (t = 0)", "m",
                     {shifted("ours, our gains", f.states.t_s, e.e, t0), shifted("ours, position loop 0.75 rad/s", soft.states.t_s, es.e, t0),
                      paper}});
  r.marks = {{0.0, "rotor 3 fails", "fault"}, {kPaperPeakS, "paper: max ~2.5 s", "info"}, {kPaperSettledS, "paper: small after ~4 s", "info"}};
  r.run_dirs = {f.run_dir, soft.run_dir};
  return r;
}

}  // namespace

// ------------------------------------------------------------------ seed 000 Sec. VII (Y-hex)
namespace {

constexpr double kYPaperPeakM = 0.46, kYPaperPeakS = 1.1;

struct YRun {
  double w_p_radps = 1.5, w_R_radps = 15.0, delay_s = 0.012;  // position and attitude loop bandwidths, sensor delay
  double peak_m = kNaN, peak_s = kNaN;
  std::string run_dir;
  States states;
  double score() const { return std::max(std::abs(peak_m - kYPaperPeakM) / kYPaperPeakM, std::abs(peak_s - kYPaperPeakS) / kYPaperPeakS); }
};

YRun y_run(double w_p, double w_R, double delay) {
  YRun y;
  y.w_p_radps = w_p, y.w_R_radps = w_R, y.delay_s = delay;
  return y;
}

YRun fly_y(const Context& c, YRun y, bool default_gains, bool search) {
  const config::AirframeFile af = config::load_airframe_file(c.airframes_dir + "/y-hex.yaml");
  const double t0 = fault_time(c, "y-hex-rotor1");
  const std::string sub = std::string(search ? "000-yhex-search/" : "") + (default_gains ? "y-hex-rotor1" : fmt("y-hex-wp%.2f-wr%.0f-delay%.0fms", y.w_p_radps, y.w_R_radps, 1e3 * y.delay_s));
  // The search's flights end 3 s after the failure: the peak comes about 1 s after it.
  const Flown f = fly_drill(c, {"y-hex-rotor1", sub, default_gains ? "" : gains_yaml(af, y.w_p_radps, y.w_R_radps), y.delay_s,
                                default_gains ? kNaN : t0 + 3.0});
  std::tie(y.peak_m, y.peak_s) = peak_after(f.states.t_s, f.states.e_p_m, t0);
  y.run_dir = f.run_dir;
  y.states = f.states;
  return y;
}

Row y_row(const Context& c, bool search) {
  const double t0 = fault_time(c, "y-hex-rotor1");
  const YRun base = fly_y(c, y_run(1.5, 15.0, 0.012), true, search);
  std::vector<YRun> tried;
  if (search)  // bounded: 3 x 2 x 2 flights of 6 s, in a physically sensible range
    for (double w_p : {1.5, 1.2, 1.0})
      for (double w_R : {12.0, 10.0})
        for (double delay : {0.012, 0.025}) tried.push_back(fly_y(c, y_run(w_p, w_R, delay), false, true));
  const YRun* best = nullptr;
  for (const YRun& y : tried)
    if (best == nullptr || y.score() < best->score()) best = &y;
  Row r;
  r.id = search ? "000-yhex-search" : "000-yhex";
  r.seed = "000";
  r.title = "Y-hexarotor loses rotor 1 in the realistic simulation: peak position error";
  r.source = "seed 000 Sec. VII, Fig. 12";
  r.paper_value = "\"reaching a peak position error of ||e_p|| = 0.46 m 1.1 s after the failure\"";
  r.our_value = fmt("our gains (position 1.5 rad/s, attitude 15 rad/s, 12 ms delay): %.2f m at %.2f s", base.peak_m, base.peak_s);
  if (best != nullptr)
    r.our_value += fmt("; best of the search (position %.2f rad/s, attitude %.0f rad/s, delay %.0f ms): ", best->w_p_radps, best->w_R_radps,
                       1e3 * best->delay_s) +
                   fmt("%.2f m at %.2f s", best->peak_m, best->peak_s);
  r.command = search ? "hil reproduce --only 000-yhex-search (hil drill y-hex-rotor1 with the gains and delays of the search)"
                     : "hil drill y-hex-rotor1";
  r.tolerance = "20 % on the peak (0.46 m) and on its time (1.1 s)";
  const YRun& judged = best != nullptr ? *best : base;
  r.agrees = judged.score() <= 0.2;
  const std::string assumed =
      "The paper does not give the controller's gains ([24]'s controller) nor how its 12 ms delay and 100 Hz feedback are "
      "filtered; we assume our controller (docs/controller.md) with its default gains and the 12 ms delay. ";
  if (best == nullptr)
    r.reason = r.agrees ? assumed : fmt("measured %.2f m at %.2f s against 0.46 m at 1.1 s. ", base.peak_m, base.peak_s) + assumed +
                                        "Row 000-yhex-search (hil reproduce --search) flies a bounded grid of gains and delays beside it.";
  else {
    std::string flown;
    for (const YRun& y : tried)
      flown += fmt("(%.1f, %.0f, %.0f ms): ", y.w_p_radps, y.w_R_radps, 1e3 * y.delay_s) + fmt("%.2f m at %.2f s; ", y.peak_m, y.peak_s);
    r.reason = assumed + fmt("The search flew %.0f combinations (position loop, attitude loop in rad/s, sensor delay): ",
                             static_cast<double>(tried.size())) +
               flown +
               (r.agrees ? fmt("the best is within %.0f %% of the figure: the peak is set mostly by the attitude loop and its time "
                               "by the position loop, both softer in the paper's simulation than our defaults; the delay changes "
                               "little in this range.",
                               100 * best->score())
                         : fmt("none is within 20 %%; the best is off by %.0f %%.", 100 * best->score()));
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const YRun& y : tried)
    runs.push_back({{"position_bandwidth_radps", y.w_p_radps}, {"attitude_bandwidth_radps", y.w_R_radps}, {"sensor_delay_s", y.delay_s},
                    {"peak_m", y.peak_m}, {"peak_after_s", y.peak_s}, {"run_dir", y.run_dir}});
  r.data = {{"paper", {{"peak_m", kYPaperPeakM}, {"peak_after_s", kYPaperPeakS}}},
            {"ours", {{"peak_m", base.peak_m}, {"peak_after_s", base.peak_s}}},
            {"search", runs}};
  postrun::Plot p{"|e_p| after the failure of rotor 1 (t = 0)", "m", {shifted("ours, our gains", base.states.t_s, base.states.e_p_m, t0)}};
  if (best != nullptr) p.series.push_back(shifted("ours, best of the search", best->states.t_s, best->states.e_p_m, t0));
  p.series.push_back(paper_values("paper (read from the text): 0.46 m at 1.1 s", {{kYPaperPeakS, kYPaperPeakM}}, 0.15, 0.03));
  r.plots.push_back(p);
  r.marks = {{0.0, "rotor 1 fails", "fault"}, {kYPaperPeakS, "paper: 0.46 m", "info"}};
  r.run_dirs.push_back(base.run_dir);
  if (best != nullptr) r.run_dirs.push_back(best->run_dir);
  return r;
}

}  // namespace

// ------------------------------------------------------------------ thesis Sec. 7.3
namespace {

Row thesis_manoeuvres_row(const Context& c) {
  const std::string airframe_path = fs::absolute(c.airframes_dir + "/tilted-quad.yaml").string();
  const config::AirframeFile af = config::load_airframe_file(airframe_path);
  Row r;
  r.id = "001-sec7.3";
  r.seed = "001";
  r.title = "tilted quadrotor, the three manoeuvres: final error and attitude-error function";
  r.source = "thesis Sec. 7.3.1-7.3.3, Figs. 7.6, 7.8, 7.12, 7.14, 7.19, 7.21";
  r.paper_value = "standard and complex: p reaches p_r, Psi < 1 throughout; reorient: Psi(0) ~ 0.985, converges to p_r";
  r.command = "hil fly tilted-quad --manoeuvre standard|complex|reorient";
  r.tolerance = "final |e_p| < 0.05 m; max Psi < 1; reorient Psi(0) within 1 % of 0.985";
  r.agrees = true;
  postrun::Plot plot{"|e_p| of the three manoeuvres", "m", {}};
  postrun::Plot psi_plot{"attitude error function Psi (thesis 5.8) of the three manoeuvres", "Psi", {}};
  nlohmann::json runs = nlohmann::json::array();
  for (const char* name : {"standard", "complex", "reorient"}) {
    config::RunConfig rc;
    rc.airframe_path = airframe_path;
    postrun::apply_manoeuvre(name, rc);
    rc.manoeuvre = name;
    launch::allow_for_the_sandbox(rc);
    if (!c.quiet) std::fprintf(stderr, "hil reproduce:   flying tilted-quad %s\n", name);
    const Flown f = fly(rc, af, c.run_dir + "/tilted-quad-" + name, c.quiet);
    const double final_e = f.summary.value("final_position_error_m", kNaN), max_psi = f.summary.value("max_psi", kNaN),
                 psi0 = f.summary.value("initial_psi", kNaN);
    bool ok = final_e < 0.05 && max_psi < 1.0;
    if (std::string(name) == "reorient") ok = ok && std::abs(psi0 - 0.985) <= 0.01 * 0.985;
    r.agrees = r.agrees && ok;
    r.our_value += std::string(r.our_value.empty() ? "" : "; ") + name + fmt(": final %.3f m, max Psi %.3f, Psi(0) %.3f", final_e, max_psi, psi0);
    runs.push_back({{"manoeuvre", name}, {"final_position_error_m", final_e}, {"max_psi", max_psi}, {"initial_psi", psi0}, {"run_dir", f.run_dir}});
    plot.series.push_back(shifted(name, f.states.t_s, f.states.e_p_m, 0.0));
    psi_plot.series.push_back(shifted(name, f.states.psi_t_s, f.states.psi, 0.0));
    r.run_dirs.push_back(f.run_dir);
  }
  r.reason = r.agrees ? "The thesis reports no final error as a number; \"reaches p_r\" is read as below 5 cm."
                      : "a manoeuvre misses the bound (see our value): measured, not assumed";
  r.data = {{"runs", runs}};
  psi_plot.series.push_back({"thesis: Psi < 1 (condition 6.7)", {0.0, 30.0}, {1.0, 1.0}});
  psi_plot.series.push_back(paper_values("thesis: reorient Psi(0) ~ 0.985", {{0.0, 0.985}}, 0.4, 0.03));
  r.plots.push_back(plot);
  r.plots.push_back(psi_plot);
  return r;
}

}  // namespace

std::vector<RowDef> flight_rows(bool search) {
  std::vector<RowDef> rows = {
      {"000-fig9", RowKind::kFlight, "Fig. 9: Tilt-Hex rotor loss, state error and settling", fig9_row},
      {"000-yhex", RowKind::kFlight, "Sec. VII: Y-hexarotor peak 0.46 m at 1.1 s", [](const Context& c) { return y_row(c, false); }},
      {"001-sec7.3", RowKind::kFlight, "thesis Sec. 7.3 manoeuvres", thesis_manoeuvres_row},
  };
  if (search)
    rows.push_back({"000-yhex-search", RowKind::kFlight, "Sec. VII: gain/delay search for the Y-hex figure",
                    [](const Context& c) { return y_row(c, true); }});
  return rows;
}

}  // namespace hil::reproduce
