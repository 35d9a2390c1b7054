// `hil replay RUN --node controller|plant` (docs/replay.md, "Node replay"): the run's
// configuration from the log's attachments (or the files beside a format 1.0 log), the output
// directory, the printed table, the reports written there and the exit status. The replay
// itself is replay::replay_node_log (hil/replay/node_replay.hpp).
#include "node_replay_command.hpp"

#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/replay/node_replay.hpp"
#include "hil/replay/run_source.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;
using replay::ReplayOptions;
using replay::RunSource;

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool write_text(const fs::path& p, const std::string& text, std::string& error) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  f.close();
  if (!f) error = "cannot write " + p.string();
  return static_cast<bool>(f);
}

// A log without attachments (format 1.0): the files beside it, RUN/config.yaml and the
// airframe file it names (and RUN/drill.yaml), stand in for them.
void attach_run_dir_files(const std::string& log_path, RunSource& src, std::vector<std::string>& notes) {
  const fs::path dir = fs::path(log_path).parent_path();
  std::vector<std::string> used;
  if (!src.has("config.yaml") && fs::exists(dir / "config.yaml")) {
    src.attached["config.yaml"] = read_text(dir / "config.yaml");
    used.push_back((dir / "config.yaml").string());
  }
  if (!src.has("airframe.yaml") && src.has("config.yaml")) {
    const fs::path config_file = dir / "config.yaml";
    try {
      // The loader resolves the airframe path; only a file that is there stands in.
      const std::string path = fs::exists(config_file) ? config::load_run_config(config_file.string()).airframe_path : "";
      if (!path.empty() && fs::exists(path)) {
        src.attached["airframe.yaml"] = read_text(path);
        used.push_back(path);
      }
    } catch (const std::exception&) {
      // Named below as missing; the attached config's loader reports its own error later.
    }
  }
  if (!src.has("drill.yaml") && fs::exists(dir / "drill.yaml")) {
    src.attached["drill.yaml"] = read_text(dir / "drill.yaml");
    used.push_back((dir / "drill.yaml").string());
  }
  if (used.empty()) return;
  std::string list;
  for (const auto& u : used) list += (list.empty() ? "" : ", ") + u;
  notes.push_back("the log does not carry the run's configuration; taken from the files beside it: " + list);
}

// The run's configuration for the replay, with the --set changes: the log's attachments
// (run_source.hpp), written into the output directory (the nodes load files), so that it
// says what was replayed.
bool load_run_setup(const ReplayOptions& o, const fs::path& out_dir, config::RunConfig& rc, std::string& log_path,
                    std::vector<std::string>& notes, std::string& error) {
  RunSource src;
  if (!replay::open_run(o.run, src, error)) return false;
  log_path = src.log_path;
  attach_run_dir_files(log_path, src, notes);
  for (const char* name : {"config.yaml", "airframe.yaml"}) {
    if (src.has(name)) continue;
    error = log_path + ": the log carries no " + std::string(name) +
            " and there is none beside it: " + (src.missing.empty() ? "cannot configure the node" : src.missing);
    return false;
  }
  for (const std::string& set : o.sets) {
    // The nodes read the run configuration made from the drill, not the drill file (as --rerun).
    if (set.rfind("drill.", 0) == 0) {
      error = "--set " + set +
              ": the replayed node reads the run configuration made from the drill; change that instead "
              "(config.faults.<i>.at_s, config.stop_opposite, config.hold_position_on_failure)";
      return false;
    }
  }
  if (!o.sets.empty() && !replay::apply_sets(o.sets, src, error)) return false;
  try {
    if (!write_text(out_dir / "config.yaml", src.attached.at("config.yaml"), error) ||
        !write_text(out_dir / "airframe.yaml", src.attached.at("airframe.yaml"), error))
      return false;
    rc = config::load_run_config((out_dir / "config.yaml").string());
    rc.airframe_path = (out_dir / "airframe.yaml").string();
    rc.run_dir = out_dir.string();
  } catch (const std::exception& e) {  // ConfigError names the file and the field
    error = e.what();
    return false;
  }
  for (const std::string& set : o.sets) notes.push_back("what-if: --set " + set);
  return true;
}

}  // namespace

int run_node_replay(const ReplayOptions& o, std::ostream& out, std::ostream& err) {
  // The output directory is named after the run: its directory, or the log file's stem.
  fs::path run = fs::path(o.run).lexically_normal();
  if (run.filename().empty()) run = run.parent_path();  // "RUN/"
  if (run.extension() == ".hlog") run = run.filename() == "run.hlog" ? fs::absolute(run).parent_path() : run.replace_extension();
  const std::string stem = "node-replay-" + run.filename().string();
  std::string out_dir;
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, stem, out_dir); !e.empty()) {
    err << "hil replay: " << e << "\n";
    return 2;
  }
  config::RunConfig rc;
  std::string log_path, error;
  std::vector<std::string> notes;
  if (!load_run_setup(o, out_dir, rc, log_path, notes, error)) {
    err << "hil replay: " << error << "\n";
    return 2;
  }
  std::ofstream node_log(fs::path(out_dir) / (o.node + ".log"));
  replay::NodeReplayResult r;
  if (!replay::replay_node_log(o.node, rc, log_path, node_log, r, error)) {
    err << "hil replay: " << error << "\n";
    return 2;
  }
  r.notes.insert(r.notes.begin(), notes.begin(), notes.end());
  replay::print_node_replay(r, out);
  if (!write_text(fs::path(out_dir) / "node_replay.json", replay::node_replay_json(r), error) ||
      !write_text(fs::path(out_dir) / "node_replay.html", replay::node_replay_html(r), error)) {
    err << "hil replay: " << error << "\n";
    return 3;
  }
  out << "report: " << (fs::path(out_dir) / "node_replay.html").string() << "\n";
  if (!r.streams.empty() && r.streams[0].compared == 0 && !r.diverged()) return 2;  // said why in the notes
  if (!r.diverged() || !r.reproducible) return 0;
  return o.sets.empty() ? 1 : 0;  // with --set the divergence is the answer
}

}  // namespace hil::cli
