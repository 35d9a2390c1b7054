// Re-run (hil/replay/rerun.hpp): the recorded run's documents into a new run directory, and the
// two logs compared. The flight is postrun::fly_prepared_run; the command is cli/rerun_command.
#include "hil/replay/rerun.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "hil/launch/prepare.hpp"
#include "hil/launch/security_dir.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/postrun/run_summary.hpp"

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

// The attached config.yaml through the run configuration's loader (it reads files).
bool load_attached_config(const RunSource& src, config::RunConfig& rc, std::string& error) {
  char templ[] = "/tmp/hil_rerun_config_XXXXXX";
  const int fd = ::mkstemp(templ);
  if (fd < 0) {
    error = "cannot create a temporary file in /tmp";
    return false;
  }
  ::close(fd);
  write_text(templ, src.attached.at("config.yaml"));
  try {
    rc = config::load_run_config(templ);
  } catch (const config::ConfigError& e) {
    fs::remove(templ);
    error = src.log_path + ": the attached config.yaml does not load: " + e.what();
    return false;
  }
  fs::remove(templ);
  return true;
}

}  // namespace

bool load_rerun(const std::string& run, const std::vector<std::string>& sets, Rerun& r, std::string& error) {
  RunSource& src = r.source;
  if (!open_run(run, src, error)) return false;
  if (!src.missing.empty()) {
    error = src.log_path + ": " + src.missing;
    return false;
  }
  for (const std::string& set : sets) {
    // The flight follows the run configuration made from the drill, not the drill file.
    if (set.rfind("drill.", 0) == 0) {
      error = "--set " + set +
              ": a re-run flies the run configuration made from the drill; change that instead "
              "(config.faults.<i>.at_s, config.duration_s, config.seed, config.stop_opposite)";
      return false;
    }
  }
  if (!apply_sets(sets, src, error) || !load_attached_config(src, r.config, error)) return false;
  if (r.config.time_mode == config::TimeMode::kRealtime) {
    error = src.log_path +
            ": a real-time run cannot be re-run bit for bit: its timing came from the wall clock and the "
            "scheduler, not from the plant (re-run lockstep runs; --set config.time_mode=lockstep for a "
            "lockstep what-if of this one)";
    return false;
  }
  return true;
}

std::string rerun_dir_stem(const std::string& run, const std::string& log_path) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) return "rerun-" + fs::absolute(run).lexically_normal().filename().string();
  return "rerun-" + fs::path(log_path).stem().string();
}

bool prepare_rerun_dir(Rerun& r, const std::string& security_dir, std::string& error) {
  config::RunConfig& rc = r.config;
  rc.airframe_path = rc.run_dir + "/airframe.yaml";
  write_text(rc.airframe_path, r.source.attached.at("airframe.yaml"));
  if (r.source.has("drill.yaml")) write_text(rc.run_dir + "/drill.yaml", r.source.attached.at("drill.yaml"));
  try {
    r.airframe = config::load_airframe_file(rc.airframe_path);
  } catch (const config::ConfigError& e) {
    error = e.what();
    return false;
  }
  if (const std::string why = launch::cannot_hover(r.airframe, rc.airframe_path); !why.empty()) {
    error = why;
    return false;
  }
  if (rc.wiring == config::Wiring::kHil) launch::allow_for_the_sandbox(rc);
  if (!security_dir.empty()) rc.security_dir = security_dir;  // else the recorded run's
  if (const std::string why = launch::run_security_problem(rc); !why.empty()) {
    error = why;
    return false;
  }
  config::save_run_config(rc, rc.run_dir + "/config.yaml");
  return true;
}

bool compare_rerun(const Rerun& r, bool what_if, RerunComparison& out, std::string& error) {
  const RunSource& src = r.source;
  const std::string new_log = r.config.run_dir + "/run.hlog";
  out.recorded_version = one_line(src.has("version") ? src.attached.at("version") : "");
  out.rerun_version = one_line(attached_version(new_log));
  try {
    out.logs = compare_run_logs(src.log_path, new_log);
  } catch (const logs::LogError& e) {
    error = e.what();
    return false;
  }
  out.drill_report_compared = what_if && !r.config.drill.empty();
  if (out.drill_report_compared) {
    // The recorded report lies beside a run directory's log; a lone log has none.
    const fs::path recorded_path = fs::path(src.log_path).parent_path() / "report.json";
    std::error_code ec;
    if (fs::is_regular_file(recorded_path, ec)) out.recorded_report = postrun::read_json_file(recorded_path.string());
  }
  return true;
}

}  // namespace hil::replay
