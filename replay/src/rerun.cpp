// `hil replay RUN --rerun [--set KEY=VALUE]`: fly the run again from what its log carries
// (config.yaml, airframe.yaml, drill.yaml; docs/replay.md "Re-run") and compare the new log
// with the old one record by record. Lockstep promises: same run, same bytes.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/launch/security_dir.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/postrun/drill_report.hpp"
#include "hil/postrun/fly_run.hpp"
#include "hil/postrun/run_summary.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/run_source.hpp"
#include "log_compare.hpp"

namespace hil::replay {

namespace {

namespace fs = std::filesystem;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The `version` attachment of a log ("" when it has none).
std::string attached_version(const std::string& log_path) {
  RunSource src;
  std::string error;
  if (!open_run(log_path, src, error) || !src.has("version")) return "";
  return src.attached.at("version");
}

std::string one_line(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  for (char& c : s) c = c == '\n' ? ';' : c;
  return s;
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

int fail(std::ostream& err, const std::string& msg, int status = 2) {
  err << "hil replay --rerun: " << msg << "\n";
  return status;
}

// Name of the run being re-run, for the new run directory's name.
std::string run_stem(const std::string& run, const std::string& log_path) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) return fs::absolute(run).lexically_normal().filename().string();
  return fs::path(log_path).stem().string();
}

// The run configuration the log carries, with the --set changes, through its validated
// loader; a real-time run is refused. 0, or the exit status.
int load_config(const ReplayOptions& o, RunSource& src, config::RunConfig& rc, std::ostream& err) {
  std::string error;
  if (!open_run(o.run, src, error)) return fail(err, error);
  if (!src.missing.empty()) return fail(err, src.log_path + ": " + src.missing);
  for (const std::string& set : o.sets) {
    // The flight follows the run configuration made from the drill, not the drill file.
    if (set.rfind("drill.", 0) == 0) {
      return fail(err, "--set " + set +
                           ": a re-run flies the run configuration made from the drill; change that instead "
                           "(config.faults.<i>.at_s, config.duration_s, config.seed, config.stop_opposite)");
    }
  }
  if (!apply_sets(o.sets, src, error)) return fail(err, error);
  char templ[] = "/tmp/hil_rerun_config_XXXXXX";
  const int fd = ::mkstemp(templ);
  if (fd < 0) return fail(err, "cannot create a temporary file in /tmp");
  ::close(fd);
  write_text(templ, src.attached.at("config.yaml"));
  try {
    rc = config::load_run_config(templ);
  } catch (const config::ConfigError& e) {
    fs::remove(templ);
    return fail(err, src.log_path + ": the attached config.yaml does not load: " + e.what());
  }
  fs::remove(templ);
  if (rc.time_mode == config::TimeMode::kRealtime) {
    return fail(err, src.log_path +
                         ": a real-time run cannot be re-run bit for bit: its timing came from the wall clock and the "
                         "scheduler, not from the plant (re-run lockstep runs; --set config.time_mode=lockstep for a "
                         "lockstep what-if of this one)");
  }
  return 0;
}

// The new run directory with the documents as the log carries them (and --set changed
// them): its own config.yaml, airframe.yaml and drill.yaml. 0, or the exit status.
int prepare_run_dir(const ReplayOptions& o, const RunSource& src, config::RunConfig& rc, config::AirframeFile& af,
                    std::ostream& err) {
  const std::string stem = "rerun-" + run_stem(o.run, src.log_path);
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, stem, rc.run_dir); !e.empty()) return fail(err, e);
  rc.airframe_path = rc.run_dir + "/airframe.yaml";
  write_text(rc.airframe_path, src.attached.at("airframe.yaml"));
  if (src.has("drill.yaml")) write_text(rc.run_dir + "/drill.yaml", src.attached.at("drill.yaml"));
  try {
    af = config::load_airframe_file(rc.airframe_path);
  } catch (const config::ConfigError& e) {
    return fail(err, e.what());
  }
  if (const std::string why = launch::cannot_hover(af, rc.airframe_path); !why.empty()) return fail(err, why);
  if (rc.wiring == config::Wiring::kHil) launch::allow_for_the_sandbox(rc);
  if (!o.security_dir.empty()) rc.security_dir = o.security_dir;  // else the recorded run's
  if (const std::string why = launch::run_security_problem(rc); !why.empty()) return fail(err, why);
  config::save_run_config(rc, rc.run_dir + "/config.yaml");
  return 0;
}

// The new log against the recorded one: `identical` or the first divergence on stdout, what
// was compared on stderr, and for a drill what-if both reports. The exit status.
int report_comparison(const ReplayOptions& o, const RunSource& src, const config::RunConfig& rc, const postrun::FlownRun& run,
                      double wall_s, std::ostream& out, std::ostream& err) {
  const std::string new_log = rc.run_dir + "/run.hlog";
  const std::string old_version = one_line(src.has("version") ? src.attached.at("version") : "");
  const std::string new_version = one_line(attached_version(new_log));
  if (old_version != new_version) {
    err << "hil replay --rerun: note: recorded by " << (old_version.empty() ? "an unknown version" : old_version)
        << ", re-run by " << new_version << ": a divergence may come from the program\n";
  }
  LogComparison c;
  try {
    c = compare_run_logs(src.log_path, new_log);
  } catch (const logs::LogError& e) {
    return fail(err, e.what(), 3);
  }
  if (!c.first) {
    out << "identical" << (o.sets.empty() ? "" : " (the change(s) altered no recorded sample)") << "\n";
  } else {
    out << "diverged: " << divergence_text(*c.first) << "\n";
  }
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
  if (!o.sets.empty() && !rc.drill.empty()) {
    // The recorded report lies beside a run directory's log; a lone log has none.
    const fs::path recorded_path = fs::path(src.log_path).parent_path() / "report.json";
    std::error_code ec;
    nlohmann::json recorded;
    if (fs::is_regular_file(recorded_path, ec)) recorded = postrun::read_json_file(recorded_path.string());
    out << "drill " << rc.drill << (recorded.is_null() ? " (no recorded report.json beside the log)" : "") << ":\n"
        << reports_side_by_side(recorded, run.report);
  }
  out << rc.run_dir << "\n";
  if (!c.first) return 0;
  return o.sets.empty() ? 1 : 0;  // a what-if is expected to diverge
}

}  // namespace

int rerun(const ReplayOptions& o, const std::string&, std::ostream& out, std::ostream& err) {
  // (The log carries the airframe: the airframes directory of today is not used.)
  RunSource src;
  config::RunConfig rc;
  if (const int status = load_config(o, src, rc, err); status != 0) return status;
  if (rc.wiring == config::Wiring::kHil && launch::reexec_in_vcan_sandbox(o.argv, rc.can_iface)) return 2;

  std::string claim_error;
  const int domain_lock = launch::claim_domain(rc.domain_id, claim_error);
  if (domain_lock < 0) return fail(err, claim_error);
  config::AirframeFile af;
  if (const int status = prepare_run_dir(o, src, rc, af, err); status != 0) {
    close(domain_lock);
    return status;
  }
  err << "hil replay --rerun: " << src.log_path << ": " << af.airframe.name << ", " << config::to_string(rc.wiring) << ", "
      << config::to_string(rc.time_mode) << ", " << rc.duration_s << " s, seed " << rc.seed
      << (rc.drill.empty() ? "" : ", drill " + rc.drill)
      << (o.sets.empty() ? "" : ", " + std::to_string(o.sets.size()) + " change(s)") << " -> " << rc.run_dir << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  const postrun::FlownRun run = postrun::fly_prepared_run(rc, af, o.quiet);
  close(domain_lock);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (run.verdict != "completed") {
    out << rc.run_dir << "\n";
    return fail(err, "the re-run did not complete: " + run.verdict, run.verdict == "interrupted" ? 130 : 3);
  }
  return report_comparison(o, src, rc, run, wall_s, out, err);
}

}  // namespace hil::replay
