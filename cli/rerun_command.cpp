// `hil replay RUN --rerun` (docs/replay.md "Re-run"): the new run directory, the DDS domain,
// the sandbox, what is printed and the exit status. The re-run itself is hil/replay/rerun.hpp.
#include "rerun_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "hil/launch/domain.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/postrun/fly_run.hpp"
#include "hil/replay/rerun.hpp"

namespace hil::cli {

namespace {

using replay::ReplayOptions;

int fail(std::ostream& err, const std::string& msg, int status = 2) {
  err << "hil replay --rerun: " << msg << "\n";
  return status;
}

std::string cell(const nlohmann::json& r, const char* key, const char* unit) {
  if (!r.is_object() || !r.contains(key) || r[key].is_null()) return "-";
  const nlohmann::json& v = r[key];
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number()) return v.dump();
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f %s", v.get<double>(), unit);
  return buf;
}

// The figures of the two drill reports side by side.
std::string reports_side_by_side(const nlohmann::json& recorded, const nlohmann::json& rerun) {
  std::string s;
  char line[160];
  std::snprintf(line, sizeof line, "  %-24s %-16s %-16s\n", "", "recorded", "re-run");
  s += line;
  const struct {
    const char* label;
    const char* key;
    const char* unit;
  } rows[] = {{"verdict", "verdict", ""},
              {"detection latency", "detection_latency_s", "s"},
              {"peak position error", "peak_position_error_m", "m"},
              {"recovery time", "recovery_time_s", "s"}};
  for (const auto& row : rows) {
    std::snprintf(line, sizeof line, "  %-24s %-16s %-16s\n", row.label, cell(recorded, row.key, row.unit).c_str(),
                  cell(rerun, row.key, row.unit).c_str());
    s += line;
  }
  return s;
}

// What was compared, on one line of `err`.
void print_compared(const replay::LogComparison& c, double wall_s, std::ostream& err) {
  err << "  " << c.samples_compared << " samples of " << c.topics << " topics compared";
  if (c.can_frames_compared > 0) err << ", " << c.can_frames_compared << " CAN frames (as a multiset)";
  if (c.discovery_frames > 0) err << ", " << c.discovery_frames << " frames of the bridge's discovery not compared";
  if (c.wall_clock_differences > 0) err << ", " << c.wall_clock_differences << " differing only in wall-clock fields";
  for (const std::string& t : c.excluded_topics) err << ", " << t;
  if (!c.excluded_topics.empty()) err << " not compared (" << c.excluded_samples << " samples; see kWallClockFields)";
  if (c.old_duplicates + c.new_duplicates > 0) {
    err << ", samples recorded twice (re-sent while an answer was late, skipped): " << c.old_duplicates << " recorded, "
        << c.new_duplicates << " re-run";
  }
  err << "; re-run took " << std::lround(wall_s * 10) / 10.0 << " s wall\n";
}

// The new log against the recorded one: `identical` or the first divergence on stdout, what
// was compared on stderr, and for a drill what-if both reports. The exit status.
int report_comparison(const ReplayOptions& o, const replay::Rerun& r, const postrun::FlownRun& run, double wall_s,
                      std::ostream& out, std::ostream& err) {
  replay::RerunComparison c;
  std::string error;
  const bool compared = replay::compare_rerun(r, !o.sets.empty(), c, error);
  if (c.recorded_version != c.rerun_version) {
    err << "hil replay --rerun: note: recorded by " << (c.recorded_version.empty() ? "an unknown version" : c.recorded_version)
        << ", re-run by " << c.rerun_version << ": a divergence may come from the program\n";
  }
  if (!compared) return fail(err, error, 3);
  if (!c.logs.first) {
    out << "identical" << (o.sets.empty() ? "" : " (the change(s) altered no recorded sample)") << "\n";
  } else {
    out << "diverged: " << replay::divergence_text(*c.logs.first) << "\n";
  }
  print_compared(c.logs, wall_s, err);
  if (c.drill_report_compared) {
    out << "drill " << r.config.drill << (c.recorded_report.is_null() ? " (no recorded report.json beside the log)" : "")
        << ":\n"
        << reports_side_by_side(c.recorded_report, run.report);
  }
  out << r.config.run_dir << "\n";
  if (!c.logs.first) return 0;
  return o.sets.empty() ? 1 : 0;  // a what-if is expected to diverge
}

}  // namespace

int run_rerun(const ReplayOptions& o, std::ostream& out, std::ostream& err) {
  // (The log carries the airframe: the airframes directory of today is not used.)
  replay::Rerun r;
  std::string error;
  if (!replay::load_rerun(o.run, o.sets, r, error)) return fail(err, error);
  config::RunConfig& rc = r.config;
  if (rc.wiring == config::Wiring::kHil && launch::reexec_in_vcan_sandbox(o.argv, rc.can_iface)) return 2;

  std::string claim_error;
  const int domain_lock = launch::claim_domain(rc.domain_id, claim_error);
  if (domain_lock < 0) return fail(err, claim_error);
  const std::string stem = replay::rerun_dir_stem(o.run, r.source.log_path);
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, stem, rc.run_dir);
      !e.empty() || !replay::prepare_rerun_dir(r, o.security_dir, error)) {
    close(domain_lock);
    return fail(err, e.empty() ? error : e);
  }
  err << "hil replay --rerun: " << r.source.log_path << ": " << r.airframe.airframe.name << ", " << config::to_string(rc.wiring)
      << ", " << config::to_string(rc.time_mode) << ", " << rc.duration_s << " s, seed " << rc.seed
      << (rc.drill.empty() ? "" : ", drill " + rc.drill)
      << (o.sets.empty() ? "" : ", " + std::to_string(o.sets.size()) + " change(s)") << " -> " << rc.run_dir << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  const postrun::FlownRun run = postrun::fly_prepared_run(rc, r.airframe, o.quiet);
  close(domain_lock);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (run.verdict != "completed") {
    out << rc.run_dir << "\n";
    return fail(err, "the re-run did not complete: " + run.verdict, run.verdict == "interrupted" ? 130 : 3);
  }
  return report_comparison(o, r, run, wall_s, out, err);
}

}  // namespace hil::cli
