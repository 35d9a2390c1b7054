// Flying a prepared run directory: the session, then what the run reports (summary.json and,
// for a drill, report.json / report.html). Shared by `hil fly`, `hil drill` and
// `hil replay --rerun`, which differ only in how they prepare the directory.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "hil/config/airframe_file.hpp"
#include "hil/config/drill_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/launch/session.hpp"

namespace hil::postrun {

struct FlownRun {
  launch::SessionResult session;  // exit_reason: of the processes
  nlohmann::json summary;         // summary.json
  // The summary's verdict: "completed", or why the run does not count (real time not held, a
  // log that lost most of a topic, a node that failed, "interrupted").
  std::string verdict;
  nlohmann::json report;  // the drill report (report.json) when rc.drill is set; else null
};

// rc.run_dir and its config.yaml must exist (launch::run_session); a drill's report is judged
// on the summary's verdict. `in_process`: the in-process lane (launch/in_process.hpp), whose
// summary adds "in_process": true and "wall_split" (startup_s, flight_s, report_s: the
// summary, report.json and report.html).
FlownRun fly_prepared_run(const config::RunConfig& rc, const config::AirframeFile& af, bool quiet, bool in_process = false);

// The thesis manoeuvres (Sec. 7.3: "standard", "complex", "reorient") and "hover": start,
// reference, duration and ground. False for an unknown name.
bool apply_manoeuvre(const std::string& name, config::RunConfig& rc);

// The run configuration of a drill (`hil drill`, `hil reproduce`): seed_override < 0 keeps the
// drill file's seed.
config::RunConfig drill_run_config(const config::DrillFile& d, const config::AirframeFile& af, std::int64_t seed_override,
                                   bool realtime_anyway, const std::string& can_iface);

}  // namespace hil::postrun
