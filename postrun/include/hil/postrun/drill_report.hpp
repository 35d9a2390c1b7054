// What a drill reports (docs/drills.md), computed from the run log after the run: detection
// latency, peak position error, time to recover static hover, final attitude, rotor speeds
// and saturation, energy per motor (seed 003 eqs. 12-15), CAN bus load, events, verdict.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/launch/session.hpp"

namespace hil::postrun {

// Static hover recovered (seed 000 Sec. VI): position error below 0.1 m and angular rate
// below 0.05 rad/s, held for 2 s; each judged on its median over the kRecoveredMedianS
// centred on a state, so that a blip shorter than half of it (a few 2 ms states just over a
// bound) does not restart the 2 s (docs/drills.md "Report").
inline constexpr double kRecoveredPositionErrorM = 0.1;
inline constexpr double kRecoveredAngularRateRadps = 0.05;
inline constexpr double kRecoveredHoldS = 2.0;
inline constexpr double kRecoveredMedianS = 0.05;

// The vehicle after the fault: its peak position error, and since when static hover held.
struct Recovery {
  double peak_position_error_m = 0.0;
  double peak_at_s = std::numeric_limits<double>::quiet_NaN();       // NaN: no state after the fault
  double recovered_at_s = std::numeric_limits<double>::quiet_NaN();  // NaN: not recovered
};

// From the vehicle states in time order (simulated time, position error, angular rate) at and after
// `fault_s`: the peak of the position error (of the states themselves), and static hover
// recovered at the start of the last stretch whose medians (over the kRecoveredMedianS
// around each state, of the states at and after `fault_s`) are within the bounds above,
// when that stretch lasted at least kRecoveredHoldS.
Recovery find_recovery(const std::vector<double>& t_s, const std::vector<double>& e_p_m, const std::vector<double>& rate_radps,
                       double fault_s);

// What decides a drill's verdict.
struct DrillOutcome {
  std::string exit_reason = "completed";  // of the run (the summary's)
  std::string stopped_because;            // " (node: text)" of the peer_silent event that ended it, or ""
  bool flew = true;                       // the run log holds vehicle states
  bool on_ground = false;
  double final_position_error_m = std::numeric_limits<double>::quiet_NaN();
  bool no_static_hover = false;  // the controller found no static hover with the rotors left
  double fault_s = 0.0;
  double recovered_at_s = std::numeric_limits<double>::quiet_NaN();
  std::string intruder;  // an "intruder" event's text: a topic written by a participant that does not own it
};

struct Verdict {
  std::string verdict;  // recovered, degraded or lost
  std::string why;
};

// recovered = static hover held after the fault; lost = on the ground, no static hover left,
// the run could not go on, or a topic was written by a participant that does not own it
// (the run's data is not the nodes' own); degraded = airborne but not settled.
Verdict drill_verdict(const DrillOutcome& o);

// The controller's own report of the loss: the first hil/controller_status sample at or
// after the fault that marks a rotor failed (failed_rotors_mask != 0); without any status
// sample, its "loss_detected" event; else none ("not reported", never guessed).
struct DetectionReport {
  double t_s = std::numeric_limits<double>::quiet_NaN();  // NaN: not detected or not reported
  std::string source;  // "controller_status", "run_event" or "not reported"
};
struct StatusSample {
  double t_s = 0.0;
  std::uint32_t failed_mask = 0;
};
DetectionReport controller_detection(const std::vector<StatusSample>& status, double loss_event_s, double fault_s);

// Reads RUN/run.hlog and the node stats; writes RUN/report.json and RUN/report.html and
// returns report.json's content.
nlohmann::json write_drill_report(const config::RunConfig& rc, const config::AirframeFile& af,
                                  const launch::SessionResult& session);

// The short table printed after a drill.
std::string drill_report_text(const nlohmann::json& r);

}  // namespace hil::postrun
