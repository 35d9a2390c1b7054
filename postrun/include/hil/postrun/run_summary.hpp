// The figures of a finished run, computed from its run log (the single source of truth).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "hil/config/run_config.hpp"

namespace hil::cli {

// A JSON file's content; an empty object when it is missing or malformed (node stats).
nlohmann::json read_json_file(const std::string& path);
// printf-style formatting of one number.
std::string fmt(const char* format, double v);

// Reads RUN/run.hlog (+ the nodes' *_stats.json) and returns summary.json's content.
nlohmann::json summarize_run(const config::RunConfig& rc, const std::string& exit_reason, double launcher_wall_s);

// The one-screen text version of it.
std::string summary_text(const nlohmann::json& s);

}  // namespace hil::cli
