#include "hil/config/drill_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>

#include "controller_yaml.hpp"
#include "fault_yaml.hpp"
#include "hil/config/airframe_file.hpp"
#include "yaml_fields.hpp"

namespace hil::config {

using namespace detail;
namespace fs = std::filesystem;

namespace {
// faults: each within the drill's duration, and none that needs the bus in a SIL drill.
void read_drill_faults(const Map& m, const std::string& path, int n, DrillFile& d) {
  const YAML::Node f = m.get("faults");
  if (!f.IsSequence()) fail(m.where("faults"), "expected a list of faults");
  for (std::size_t i = 0; i < f.size(); ++i) {
    Fault fault = read_fault(f[i], path, "faults[" + std::to_string(i) + "]", n);
    require(fault.t_s < d.duration_s, {path, f[i].Mark(), "faults[" + std::to_string(i) + "].at_s"},
            "at " + fmt(fault.t_s) + " s is not within the drill's " + fmt(d.duration_s) + " s");
    if (fault.needs_can_bus() && d.wiring == Wiring::kSil) {
      fail({path, f[i].Mark(), "faults[" + std::to_string(i) + "].kind"}, std::string(to_string(fault.kind)) +
                                                                              (fault.node.empty() ? "" : " of " + fault.node) +
                                                                              " needs the CAN bus: set wiring: hil");
    }
    d.faults.push_back(fault);
  }
}
}  // namespace

DrillFile load_drill_file(const std::string& path, const std::string& airframes_dir) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the drill file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  const Map m(root, path, "",
              {"name", "description", "airframe", "wiring", "time_mode", "duration_s", "seed", "start_W_m", "reference_W_m",
               "reference_rpy_deg", "ideal_sensor", "ideal_motors", "failsafe", "faults", "controller"});
  DrillFile d;
  d.source = path;
  d.name = m.has("name") ? m.text("name") : fs::path(path).stem().string();
  if (m.has("description")) d.description = m.text("description");
  // Airframe names resolve against the shipped ones; relative paths against the drill file.
  std::string af = m.text("airframe");
  if (af.find('/') != std::string::npos && fs::path(af).is_relative()) af = (fs::path(path).parent_path() / af).string();
  try {
    d.airframe = resolve_airframe(af, airframes_dir);
  } catch (const ConfigError& e) {
    fail(m.where("airframe"), e.what());
  }
  const AirframeFile airframe = load_airframe_file(d.airframe);
  const int n = airframe.airframe.n_rotors();
  if (m.has("wiring")) d.wiring = read_wiring(m, "wiring");
  if (m.has("time_mode")) d.time_mode = read_time_mode(m, "time_mode");
  d.duration_s = m.number_or("duration_s", d.duration_s);
  require(d.duration_s > 0 && d.duration_s <= 3600, m.where("duration_s"), "must be in (0, 3600] s, got " + fmt(d.duration_s));
  const double seed = m.number_or("seed", 1);
  require(seed >= 0 && seed == std::floor(seed), m.where("seed"), "must be a whole number >= 0, got " + fmt(seed));
  d.seed = static_cast<std::uint64_t>(seed);
  if (m.has("start_W_m")) d.start_W_m = m.vec3("start_W_m");
  d.reference_W_m = m.has("reference_W_m") ? m.vec3("reference_W_m") : d.start_W_m;
  if (m.has("reference_rpy_deg")) d.reference_rpy_deg = m.vec3("reference_rpy_deg");
  if (m.has("ideal_sensor")) d.ideal_sensor = m.get("ideal_sensor").as<bool>();
  if (m.has("ideal_motors")) d.ideal_motors = m.get("ideal_motors").as<bool>();
  if (m.has("controller")) d.controller = read_controller(m, "controller");
  if (m.has("failsafe")) {
    const Map f(m.get("failsafe"), path, "failsafe", {"stop_opposite", "hold_position_on_failure"});
    if (f.has("stop_opposite")) {
      read_stop_opposite(f, "stop_opposite");
      d.stop_opposite = f.text("stop_opposite");
    }
    if (f.has("hold_position_on_failure")) {
      d.hold_position_on_failure = f.get("hold_position_on_failure").as<bool>();
      d.hold_position_given = true;
    }
  }
  if (m.has("faults")) read_drill_faults(m, path, n, d);
  std::stable_sort(d.faults.begin(), d.faults.end(), [](const Fault& a, const Fault& b) { return a.t_s < b.t_s; });
  return d;
}

std::string resolve_drill(const std::string& name_or_path, const std::string& drills_dir) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".yaml" ||
                               fs::path(name_or_path).extension() == ".yml";
  if (looks_like_path) return name_or_path;
  const fs::path candidate = fs::path(drills_dir) / (name_or_path + ".yaml");
  if (fs::exists(candidate)) return candidate.string();
  std::vector<std::string> names;
  if (fs::is_directory(drills_dir)) {
    for (const auto& e : fs::directory_iterator(drills_dir)) {
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  throw ConfigError("no drill named '" + name_or_path + "' (shipped: " + join(names) + "; or give a path to a YAML file)");
}

}  // namespace hil::config
