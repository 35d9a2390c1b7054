#include "hil/postrun/run_dirs.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace hil::postrun {

namespace {

namespace fs = std::filesystem;

std::int64_t mtime_s(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return 0;
  const auto sys = std::chrono::file_clock::to_sys(t);
  return std::chrono::duration_cast<std::chrono::seconds>(sys.time_since_epoch()).count();
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return {};
  return nlohmann::json::parse(in, nullptr, false);  // discarded (not an object) when unparsable
}

// A recorder holds an exclusive flock on the log it writes (logs/FORMAT.md "Writing").
bool log_in_use(const fs::path& log) {
  const int fd = ::open(log.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return busy;
}

std::uint64_t tree_bytes(const fs::path& dir, bool& running) {
  std::uint64_t bytes = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    bytes += it->file_size(ec);
    if (it->path().filename() == "run.hlog" && log_in_use(it->path())) running = true;
  }
  return bytes;
}

// "20261223-213005-drill-tilt-hex-rotor1" -> "drill" (the stem `hil` gave it), else "".
std::string kind_from_name(const std::string& name) {
  if (name.size() < 17 || name[8] != '-' || name[15] != '-') return "";
  const std::string rest = name.substr(16);
  for (const char* k : {"drill", "fly", "campaign", "rerun", "replay"}) {
    if (rest.rfind(k, 0) == 0) return k == std::string("rerun") ? "replay" : k;
  }
  return "";
}

// A campaign directory: its campaign.yaml, and campaign.json once the table is made.
bool describe_campaign(const fs::path& dir, RunDir& r) {
  if (!fs::is_regular_file(dir / "campaign.yaml")) return false;
  r.kind = "campaign";
  r.time_s = mtime_s(dir / "campaign.yaml");
  const nlohmann::json j = read_json(dir / "campaign.json");
  if (j.is_object() && j.contains("disagreements")) {
    const int n = j["disagreements"].get<int>();
    r.verdict = n == 0 ? "all agree" : std::to_string(n) + " disagree";
  } else {
    r.verdict = "no table";
  }
  return true;
}

// A `hil reproduce` directory: its reproduce.json (written at the end; its flights inside are
// runs of their own, kept or removed with it).
bool describe_reproduce(const fs::path& dir, RunDir& r) {
  if (!fs::is_regular_file(dir / "reproduce.json")) return false;
  r.kind = "reproduce";
  r.time_s = mtime_s(dir / "reproduce.json");
  const nlohmann::json j = read_json(dir / "reproduce.json");
  r.verdict = j.is_object() && j.contains("differ") ? std::to_string(j["differ"].get<int>()) + " differ" : "";
  return true;
}

// A run of `hil fly` / `hil drill` / a rerun: config.yaml with its airframe; a node replay's
// node_replay.json.
bool describe_flight(const fs::path& dir, RunDir& r) {
  const fs::path config = dir / "config.yaml";
  if (fs::is_regular_file(dir / "node_replay.json") && !fs::exists(config)) {
    r.kind = "replay";
    r.time_s = mtime_s(dir / "node_replay.json");
    const nlohmann::json j = read_json(dir / "node_replay.json");
    r.verdict = j.is_object() && j.contains("identical") ? (j["identical"].get<bool>() ? "identical" : "differs") : "";
    return true;
  }
  if (!fs::is_regular_file(config)) return false;
  YAML::Node y;
  try {
    y = YAML::LoadFile(config.string());
  } catch (const YAML::Exception&) {
    return false;  // not the file `hil` writes
  }
  if (!y.IsMap() || !y["airframe"] || !y["airframe"].IsScalar()) return false;
  r.airframe = fs::path(y["airframe"].as<std::string>()).stem().string();
  r.time_s = mtime_s(config);
  const std::string by_name = kind_from_name(r.name);
  r.kind = !by_name.empty() ? by_name : y["drill"] ? "drill" : "fly";
  const nlohmann::json report = read_json(dir / "report.json");
  if (report.is_object() && report.contains("verdict")) {
    r.verdict = report["verdict"].get<std::string>();
  } else if (fs::exists(dir / "summary.json")) {
    r.verdict = "flown";
  }
  return true;
}

std::optional<RunDir> describe(const fs::path& dir) {
  RunDir r;
  r.path = dir.string();
  r.name = dir.filename().string();
  if (!describe_campaign(dir, r) && !describe_reproduce(dir, r) && !describe_flight(dir, r)) return std::nullopt;
  r.bytes = tree_bytes(dir, r.running);
  return r;
}

}  // namespace

RunScan scan_runs(const std::string& root) {
  RunScan scan;
  std::error_code ec;
  fs::directory_iterator it(root, ec);
  if (ec) throw std::runtime_error("cannot list run directory root '" + root + "': " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    // Symbolic links are never followed (nor removed): a link is not a run of this root.
    const bool dir = it->is_directory(ec) && !it->is_symlink(ec);
    std::optional<RunDir> run = dir ? describe(it->path()) : std::nullopt;
    if (run) {
      scan.runs.push_back(std::move(*run));
    } else {
      scan.not_runs.push_back(it->path().filename().string());
    }
  }
  std::sort(scan.runs.begin(), scan.runs.end(),
            [](const RunDir& a, const RunDir& b) { return a.time_s != b.time_s ? a.time_s > b.time_s : a.name > b.name; });
  std::sort(scan.not_runs.begin(), scan.not_runs.end());
  return scan;
}

std::vector<const RunDir*> select_prune(const RunScan& scan, const PruneRule& rule, std::int64_t now_s) {
  std::vector<const RunDir*> out;
  if (!rule.keep_newest && !rule.older_than_days) return out;
  for (std::size_t k = 0; k < scan.runs.size(); ++k) {
    const RunDir& r = scan.runs[k];
    if (rule.keep_newest && k < *rule.keep_newest) continue;
    if (rule.older_than_days && static_cast<double>(now_s - r.time_s) < *rule.older_than_days * 86400.0) continue;
    if (!r.running) out.push_back(&r);
  }
  return out;
}

std::string remove_run(const RunDir& run) {
  const std::optional<RunDir> again = describe(run.path);
  if (!again) return run.path + " is no longer a run directory: left alone";
  if (again->running) return run.path + " is being recorded (its run.hlog is locked): left alone";
  std::error_code ec;
  fs::remove_all(run.path, ec);
  return ec ? "cannot remove " + run.path + ": " + ec.message() : "";
}

}  // namespace hil::postrun
