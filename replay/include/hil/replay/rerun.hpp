// Re-run (`hil replay RUN --rerun`, docs/replay.md "Re-run"): a recorded lockstep run flown
// again from what its log carries (config.yaml, airframe.yaml, drill.yaml), possibly changed
// by --set, and the new log compared with the old one record by record. Lockstep promises:
// same run, same bytes. The steps a caller takes, in order:
//   load_rerun          the recorded run's configuration, changed, validated
//   prepare_rerun_dir   the new run directory (the caller makes it) gets its documents
//   postrun::fly_prepared_run(r.config, r.airframe, quiet)   the flight (hil/postrun/fly_run.hpp)
//   compare_rerun       the two logs (and for a drill what-if both reports)
// The command (cli/rerun_command.cpp) chooses the run directory, claims the DDS domain,
// prints and decides the exit status.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/replay/log_compare.hpp"
#include "hil/replay/run_source.hpp"

namespace hil::replay {

struct Rerun {
  RunSource source;               // the recorded run: its log and attachments (--set applied)
  config::RunConfig config;       // the run configuration the log carries, changed
  config::AirframeFile airframe;  // loaded by prepare_rerun_dir
};

// The run configuration the log of RUN (a run directory or a .hlog file) carries, with the
// `sets` changes, through its validated loader. False with `error` (file, key, reason) when
// the log lacks the documents, a change is refused (drill.* keys: the flight follows the run
// configuration made from the drill) or does not validate, or the run was real time.
bool load_rerun(const std::string& run, const std::vector<std::string>& sets, Rerun& r, std::string& error);

// The name for the new run directory: "rerun-" and the run directory's name or the log's stem.
std::string rerun_dir_stem(const std::string& run, const std::string& log_path);

// Writes the documents as the log carries them (and the changes made them) into
// r.config.run_dir, which must exist: airframe.yaml, drill.yaml, config.yaml (the last with
// the run directory, the sandbox allowances and `security_dir` when not empty, else the
// recorded run's). Loads the airframe and checks that it hovers. False with `error`.
bool prepare_rerun_dir(Rerun& r, const std::string& security_dir, std::string& error);

struct RerunComparison {
  std::string recorded_version;  // the logs' `version` attachments on one line; "" unknown
  std::string rerun_version;
  LogComparison logs;
  // A drill what-if: the report.json beside the recorded log (null when there is none, as
  // beside a lone log); `drill_report_compared` says whether to show it with the new one.
  bool drill_report_compared = false;
  nlohmann::json recorded_report;
};

// The new log (r.config.run_dir/run.hlog) against the recorded one. `what_if`: the run was
// changed (--set), so a drill's recorded report is read for the side-by-side. False with
// `error` (naming the file) when a log cannot be read.
bool compare_rerun(const Rerun& r, bool what_if, RerunComparison& out, std::string& error);

}  // namespace hil::replay
