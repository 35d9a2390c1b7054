// What a drill reports (docs/drills.md), computed from the run log after the run: detection
// latency, peak position error, time to recover static hover, final attitude, rotor speeds
// and saturation, energy per motor (seed 003 eqs. 12-15), CAN bus load, events, verdict.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "session.hpp"

namespace hil::cli {

// Static hover recovered (seed 000 Sec. VI): position error below 0.1 m and angular rate
// below 0.05 rad/s, held for 2 s.
inline constexpr double kRecoveredPositionErrorM = 0.1;
inline constexpr double kRecoveredAngularRateRadps = 0.05;
inline constexpr double kRecoveredHoldS = 2.0;

// Reads RUN/run.hlog and the node stats; writes RUN/report.json and RUN/report.html and
// returns report.json's content.
nlohmann::json write_drill_report(const config::RunConfig& rc, const config::AirframeFile& af, const SessionResult& session);

// The short table printed after a drill.
std::string drill_report_text(const nlohmann::json& r);

}  // namespace hil::cli
