#include "hil/postrun/fly_run.hpp"

#include <fstream>

#include "hil/postrun/drill_report.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::postrun {

FlownRun fly_prepared_run(const config::RunConfig& rc, const config::AirframeFile& af, bool quiet) {
  FlownRun run;
  run.session = launch::run_session(rc, af.airframe.n_rotors(), quiet);
  run.summary = summarize_run(rc, run.session.exit_reason, run.session.wall_s);
  std::ofstream(rc.run_dir + "/summary.json") << run.summary.dump(2) << "\n";
  run.verdict = run.summary["exit_reason"].get<std::string>();
  if (!rc.drill.empty()) {
    launch::SessionResult judged = run.session;
    judged.exit_reason = run.verdict;
    run.report = write_drill_report(rc, af, judged);
  }
  return run;
}

}  // namespace hil::postrun
