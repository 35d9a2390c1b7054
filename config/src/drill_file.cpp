#include "hil/config/drill_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "controller_yaml.hpp"
#include "fault_yaml.hpp"
#include "hil/config/airframe_file.hpp"
#include "yaml_fields.hpp"

namespace hil::config {

using namespace detail;
namespace fs = std::filesystem;

namespace {
using DrillField = Field<DrillFile>;

// What the table's readers need besides the file (its writers need none of it): where
// airframe names resolve, and the airframe's rotor count (set by the airframe row, checked
// by the faults row).
struct DrillReading {
  std::string airframes_dir;
  int n_rotors = 0;
};

// Airframe names resolve against the shipped ones; relative paths against the drill file.
// The airframe must load. Written as an absolute path: the file may be written elsewhere.
DrillField airframe_row(DrillReading& r) {
  return {"airframe",
          [&r](const Map& m, const char* k, DrillFile& d) {
            std::string af = m.text(k);
            if (af.find('/') != std::string::npos && fs::path(af).is_relative())
              af = (fs::path(d.source).parent_path() / af).string();
            try {
              d.airframe = resolve_airframe(af, r.airframes_dir);
            } catch (const ConfigError& e) {
              fail(m.where(k), e.what());
            }
            r.n_rotors = load_airframe_file(d.airframe).airframe.n_rotors();
          },
          [](YAML::Emitter& e, const char* k, const DrillFile& d) {
            e << YAML::Key << k << YAML::Value << (d.airframe.empty() ? d.airframe : fs::absolute(d.airframe).string());
          }};
}

// faults: each within the drill's duration, and none that needs the bus in a SIL drill.
void read_drill_faults(const Map& m, const char* key, int n, DrillFile& d) {
  const YAML::Node f = m.get(key);
  if (!f.IsSequence()) fail(m.where(key), "expected a list of faults");
  for (std::size_t i = 0; i < f.size(); ++i) {
    const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
    Fault fault = read_fault(f[i], m.source(), at, n);
    require(fault.t_s < d.duration_s, {m.source(), f[i].Mark(), at + ".at_s"},
            "at " + fmt(fault.t_s) + " s is not within the drill's " + fmt(d.duration_s) + " s");
    if (fault.needs_can_bus() && d.wiring == Wiring::kSil) {
      const std::string what = std::string(to_string(fault.kind)) + (fault.node.empty() ? "" : " of " + fault.node);
      fail({m.source(), f[i].Mark(), at + ".kind"}, what + " needs the CAN bus: set wiring: hil");
    }
    d.faults.push_back(fault);
  }
}

// The drill file's keys (docs/drills.md "Drill file"), in the order they are read and
// written. What the file may leave out is written only when given.
std::vector<DrillField> drill_fields(DrillReading& r) {
  using D = DrillFile;
  return {
      name_or_file_stem("name", &D::name),
      text("description", &D::description),
      airframe_row(r),
      choice("wiring", &D::wiring, read_wiring),
      choice("time_mode", &D::time_mode, read_time_mode),
      number("duration_s", &D::duration_s,
             [](double v, const D&) { return unless(v > 0 && v <= 3600, "must be in (0, 3600] s, got " + fmt(v)); }),
      number("seed", &D::seed,
             [](double v, const D&) { return unless(v >= 0 && whole(v), "must be a whole number >= 0, got " + fmt(v)); }),
      vec3("start_W_m", &D::start_W_m),
      {"reference_W_m", [](const Map& m, const char* k, D& d) { d.reference_W_m = m.has(k) ? m.vec3(k) : d.start_W_m; },
       [](YAML::Emitter& e, const char* k, const D& d) {
         if (d.reference_W_m != d.start_W_m) emit_vec3(e, k, d.reference_W_m);  // the file's default is the start
       }},
      vec3("reference_rpy_deg", &D::reference_rpy_deg),
      boolean("ideal_sensor", &D::ideal_sensor, false),
      boolean("ideal_motors", &D::ideal_motors, false),
      section<D>("failsafe", {optional_choice("stop_opposite", &D::stop_opposite, read_stop_opposite),
                              optional_boolean("hold_position_on_failure", &D::hold_position_on_failure)}),
      {"faults", [&r](const Map& m, const char* k, D& d) { if (m.has(k)) read_drill_faults(m, k, r.n_rotors, d); },
       [](YAML::Emitter& e, const char* k, const D& d) {
         if (!d.faults.empty()) emit_faults(e, k, d.faults);
       }},
      {"controller", [](const Map& m, const char* k, D& d) { if (m.has(k)) d.controller = read_controller(m, k); },
       [](YAML::Emitter& e, const char* k, const D& d) { emit_controller(e, k, d.controller); }},
  };
}
}  // namespace

DrillFile load_drill_file(const std::string& path, const std::string& airframes_dir) {
  const YAML::Node root = load_yaml_file(path, "the drill file");
  DrillFile d;
  d.source = path;
  DrillReading r{airframes_dir};
  read_fields(root, path, "", drill_fields(r), d);
  std::stable_sort(d.faults.begin(), d.faults.end(), [](const Fault& a, const Fault& b) { return a.t_s < b.t_s; });
  return d;
}

void save_drill_file(const DrillFile& d, const std::string& path, const std::string& comment) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);  // every double reads back exactly (as save_run_config)
  e << YAML::BeginMap;
  DrillReading unused;  // the writers read nothing
  write_fields(e, drill_fields(unused), d);
  e << YAML::EndMap;
  if (!e.good()) throw ConfigError(path + ": cannot write the drill file: " + e.GetLastError());
  std::string header = "# " + comment;  // each line of the comment a YAML comment
  for (std::size_t at = header.find('\n'); at != std::string::npos; at = header.find('\n', at + 1)) header.insert(at + 1, "# ");
  std::ofstream out(path);
  out << header << "\n" << e.c_str() << "\n";
  if (!out) throw ConfigError(path + ": cannot write the drill file");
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
