#include "hil/postrun/fly_run.hpp"

#include <chrono>
#include <fstream>

#include "hil/launch/in_process.hpp"

#include "hil/postrun/drill_report.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::postrun {

FlownRun fly_prepared_run(const config::RunConfig& rc, const config::AirframeFile& af, bool quiet, bool in_process) {
  FlownRun run;
  run.session = in_process ? launch::run_in_process(rc, quiet) : launch::run_session(rc, af.airframe.n_rotors(), quiet);
  const auto t0 = std::chrono::steady_clock::now();
  run.summary = summarize_run(rc, run.session.exit_reason, run.session.wall_s);
  run.verdict = run.summary["exit_reason"].get<std::string>();
  if (!in_process) std::ofstream(rc.run_dir + "/summary.json") << run.summary.dump(2) << "\n";
  if (!rc.drill.empty()) {
    launch::SessionResult judged = run.session;
    judged.exit_reason = run.verdict;
    run.report = write_drill_report(rc, af, judged);
  }
  if (in_process) {
    // Written last, with what the reports took.
    run.summary["in_process"] = true;
    run.summary["wall_split"] = {{"startup_s", run.session.startup_s},
                                 {"flight_s", run.session.flight_s},
                                 {"report_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    std::ofstream(rc.run_dir + "/summary.json") << run.summary.dump(2) << "\n";
  }
  return run;
}

}  // namespace hil::postrun
