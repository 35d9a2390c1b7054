#include "hil/replay/run_source.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "hil/config/airframe_file.hpp"
#include "hil/config/drill_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/logs/summary.hpp"

namespace hil::replay {

namespace {

namespace fs = std::filesystem;

// The documents `--set` can change: KEY prefix -> attachment name (logs/FORMAT.md).
struct Document {
  const char* prefix;
  const char* attachment;
};
constexpr Document kDocuments[] = {{"config", "config.yaml"}, {"airframe", "airframe.yaml"}, {"drill", "drill.yaml"}};

// Whether the attached run configuration names a drill (`drill:` non-empty).
bool is_drill(const std::string& config_text) {
  try {
    const YAML::Node root = YAML::Load(config_text);
    return root.IsMap() && root["drill"] && root["drill"].IsScalar() && !root["drill"].Scalar().empty();
  } catch (const YAML::Exception&) {
    return false;  // the loader says what is wrong when the run is re-flown
  }
}

std::string describe_missing(const RunSource& src, bool format_1_0) {
  std::vector<std::string> absent;
  if (!src.has("config.yaml")) absent.push_back("the run configuration (config.yaml)");
  if (!src.has("airframe.yaml")) absent.push_back("the airframe (airframe.yaml)");
  if (src.has("config.yaml") && is_drill(src.attached.at("config.yaml")) && !src.has("drill.yaml")) {
    absent.push_back("the drill file (drill.yaml)");
  }
  if (absent.empty()) return "";
  std::string list;
  for (std::size_t k = 0; k < absent.size(); ++k) list += (k == 0 ? "" : k + 1 == absent.size() ? " and " : ", ") + absent[k];
  const bool no_config = !src.has("config.yaml") || !src.has("airframe.yaml");
  return std::string(format_1_0 ? "format 1.0 log" : "log") + " without " + list + ": it plays, but cannot be re-run" +
         (no_config ? " or node-replayed" : "");
}

// A temporary file holding `text` (removed by the destructor), for the path-based loaders.
class TempFile {
 public:
  TempFile(const std::string& stem, const std::string& text) {
    std::string templ = (fs::temp_directory_path() / ("hil_replay_" + stem + "_XXXXXX.yaml")).string();
    const int fd = ::mkstemps(templ.data(), 5);
    if (fd < 0) throw std::runtime_error("cannot create a temporary file in " + fs::temp_directory_path().string());
    ::close(fd);
    path_ = templ;
    std::ofstream(path_) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Whether `s` is a list index ("0", "12").
bool is_index(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

std::vector<std::string> split_dots(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// Sets `path` (map keys and list indices) in `root` to `value`. Missing map keys are
// created (an airframe without a `controller:` section gets one); the validated loader
// then refuses keys that do not exist. Returns an error, "" on success.
std::string set_path(YAML::Node root, const std::vector<std::string>& path, const YAML::Node& value) {
  YAML::Node node;
  node.reset(root);  // reset(): rebinds; operator= would overwrite the tree
  for (std::size_t k = 0; k < path.size(); ++k) {
    const std::string& part = path[k];
    const bool last = k + 1 == path.size();
    if (part.empty()) return "empty path element";
    YAML::Node child;
    if (node.IsSequence()) {
      if (!is_index(part)) return "'" + part + "' is not an index into a list";
      const std::size_t i = std::stoul(part);
      if (i >= node.size()) return "index " + part + " is past the end of a list of " + std::to_string(node.size());
      if (last) {
        node[i] = value;
        return "";
      }
      child.reset(node[i]);
    } else if (node.IsMap() || node.IsNull()) {
      if (last) {
        node[part] = value;
        return "";
      }
      if (!node[part]) node[part] = YAML::Node(YAML::NodeType::Map);
      child.reset(node[part]);
    } else {
      return "'" + path[k - 1] + "' is a value, not a section";
    }
    node.reset(child);
  }
  return "";
}

// Loads the changed document with its normal validated loader; the loader's message, or "".
// `text` with every `from` replaced by `to`.
std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); !from.empty() && at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// Loads the changed document with its normal validated loader; the loader's message (with the
// temporary files named as the documents they hold), or "".
std::string validate(const std::string& prefix, const RunSource& src, const std::string& text) {
  std::vector<std::pair<std::string, std::string>> names;  // temporary path -> document name
  try {
    if (prefix == "config") {
      TempFile f("config", text);
      names.emplace_back(f.path(), "config.yaml");
      config::load_run_config(f.path());
    } else if (prefix == "airframe") {
      config::load_airframe_text(text, "airframe.yaml");
    } else {
      // The drill names its airframe; validate against the attached one, not whatever the
      // airframes directory holds now.
      if (!src.has("airframe.yaml")) return "the log carries no airframe.yaml to check the drill against";
      TempFile af("airframe", src.attached.at("airframe.yaml"));
      YAML::Node drill = YAML::Load(text);
      drill["airframe"] = af.path();
      YAML::Emitter e;
      e << drill;
      TempFile f("drill", e.c_str());
      names.emplace_back(f.path(), "drill.yaml");
      names.emplace_back(af.path(), "airframe.yaml");
      config::load_drill_file(f.path(), fs::path(af.path()).parent_path().string());
    }
  } catch (const std::exception& e) {
    std::string msg = dynamic_cast<const YAML::Exception*>(&e) != nullptr ? std::string("malformed YAML: ") + e.what() : e.what();
    for (const auto& [path, name] : names) msg = replace_all(msg, path, name);
    return msg;
  }
  return "";
}

}  // namespace

bool open_run(const std::string& run, RunSource& out, std::string& error) {
  out = RunSource{};
  std::error_code ec;
  if (fs::is_directory(run, ec)) {
    out.log_path = (fs::path(run) / "run.hlog").string();
    if (!fs::is_regular_file(out.log_path, ec)) {
      error = "'" + run + "' is a directory without a run log (run.hlog): not a run directory";
      return false;
    }
  } else if (fs::is_regular_file(run, ec)) {
    out.log_path = run;
  } else {
    error = "'" + run + "': no such run directory or run log";
    return false;
  }
  bool format_1_0 = false;
  try {
    logs::RunLogReader reader;
    reader.open(out.log_path);
    format_1_0 = reader.header().version_minor == 0 && !reader.stats().header_damaged;
    logs::Record record;
    while (reader.next(record)) {
      if (const auto* a = std::get_if<logs::AttachmentRecord>(&record.body)) {
        // An appender adds only names the file lacks, so a name repeats only when its first
        // record is damaged (not returned): the intact one is the one there is.
        out.attached.emplace(a->name, a->content);
      }
    }
  } catch (const logs::LogError& e) {
    error = e.what();
    return false;
  }
  out.missing = describe_missing(out, format_1_0);
  error = "";
  return true;
}

bool apply_sets(const std::vector<std::string>& sets, RunSource& src, std::string& error) {
  for (const std::string& set : sets) {
    const std::size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0) {
      error = "--set '" + set + "': expected KEY=VALUE, e.g. config.seed=7 or airframe.controller.k_p=6";
      return false;
    }
    const std::string key = set.substr(0, eq);
    const std::string value_text = set.substr(eq + 1);
    const std::string where = "--set " + key + "=" + value_text;
    const std::vector<std::string> path = split_dots(key);
    const Document* doc = nullptr;
    for (const Document& d : kDocuments) {
      if (path[0] == d.prefix) doc = &d;
    }
    if (doc == nullptr || path.size() < 2) {
      error = where + ": the key must start with config., airframe. or drill. and name a field (e.g. config.seed)";
      return false;
    }
    if (!src.has(doc->attachment)) {
      error = where + ": the log carries no " + std::string(doc->attachment);
      return false;
    }
    YAML::Node value;
    YAML::Node root;
    try {
      value = YAML::Load(value_text);  // a scalar, or a flow list such as [2.5, 2.5, 0.2]
      root = YAML::Load(src.attached.at(doc->attachment));
    } catch (const YAML::Exception& e) {
      error = where + ": malformed YAML: " + e.what();
      return false;
    }
    if (const std::string e = set_path(root, {path.begin() + 1, path.end()}, value); !e.empty()) {
      error = where + ": " + e + " in " + doc->attachment;
      return false;
    }
    YAML::Emitter emitter;
    emitter << root;
    const std::string changed = std::string(emitter.c_str()) + "\n";
    if (const std::string e = validate(doc->prefix, src, changed); !e.empty()) {
      error = where + ": the changed " + doc->attachment + " does not load: " + e;
      return false;
    }
    src.attached[doc->attachment] = changed;
  }
  error = "";
  return true;
}

void print_log_damage(const logs::ReadStats& read, std::ostream& out) {
  logs::print_damage(out, read, "  ");
  if (read.header_damaged) out << "  file header: damaged\n";
}

}  // namespace hil::replay
