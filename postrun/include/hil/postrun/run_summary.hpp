// The figures of a finished run (summary.json), computed from its run log (the single source
// of truth) and the nodes' stats.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "hil/config/run_config.hpp"

namespace hil::postrun {

// A JSON file's content; an empty object when it is missing or malformed (node stats).
nlohmann::json read_json_file(const std::string& path);
// printf-style formatting of one number.
std::string fmt(const char* format, double v);

// Reads RUN/run.hlog (+ the nodes' *_stats.json) and returns summary.json's content.
nlohmann::json summarize_run(const config::RunConfig& rc, const std::string& exit_reason, double launcher_wall_s);

// Whether a real-time run held real time (summary.json's "realtime"), from the plant's, the
// controller's and (HIL) the CAN bridge's stats over `sim_s` simulated seconds.
nlohmann::json realtime_verdict(const config::RunConfig& rc, const nlohmann::json& plant, const nlohmann::json& ctl,
                                const nlohmann::json& bridge, double sim_s);

// The one-screen text version of it.
std::string summary_text(const nlohmann::json& s);

}  // namespace hil::postrun
