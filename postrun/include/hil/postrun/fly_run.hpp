// Flying a prepared run directory: the session, then what the run reports (summary.json and,
// for a drill, report.json / report.html). Shared by `hil fly`, `hil drill` and
// `hil replay --rerun`, which differ only in how they prepare the directory.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "hil/config/airframe_file.hpp"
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

}  // namespace hil::postrun
