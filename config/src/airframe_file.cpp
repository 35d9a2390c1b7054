#include "hil/config/airframe_file.hpp"

#include <yaml-cpp/yaml.h>

#include "fault_yaml.hpp"
#include "yaml_fields.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>
#include <vector>

namespace hil::config {

namespace {

using namespace detail;
namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

// ---- propulsion ---------------------------------------------------------------

const std::vector<std::string> kPropulsionKeys = {"c_f_Ns2", "c_tau_Nms2", "min_speed_radps", "max_speed_radps",
                                                  "time_constant_s"};

// Physically plausible ranges (docs/airframes.md, "Limits"): wide enough for any multirotor
// from a sub-gram micro drone to a 100 t lifter, narrow enough that every number derived from
// them (weight, thrust, F1, F2, hover speeds, gains) is a finite double.
struct Limit {
  double lo, hi;
  const char* unit;
};
constexpr Limit kMass{1e-4, 1e5, "kg"};
constexpr Limit kGravity{1e-2, 1e2, "m/s^2"};
constexpr Limit kInertia{1e-12, 1e6, "kg m^2"};  // each principal moment
constexpr Limit kLength{1e-3, 1e2, "m"};         // arm length
constexpr Limit kPosition{0.0, 1e2, "m"};        // |component| of a rotor position, coaxial offset
constexpr Limit kThrustCoefficient{1e-12, 1e2, "N/(rad/s)^2"};
constexpr Limit kDragCoefficient{1e-15, 1e2, "N m/(rad/s)^2"};
constexpr Limit kSpeed{0.0, 1e5, "rad/s"};
constexpr Limit kTimeConstant{1e-5, 10.0, "s"};
constexpr double kGainMax = 1e9;  // controller gains (SI units of each gain)

std::string range_text(const Limit& l) { return "[" + fmt(l.lo) + ", " + fmt(l.hi) + "] " + l.unit; }
bool within(double v, const Limit& l) { return v >= l.lo && v <= l.hi; }
void require_within(double v, const Limit& l, const Where& w, const std::string& what) {
  require(within(v, l), w, what + " must be within " + range_text(l) + ", got " + fmt(v));
}

// Reads the propulsion fields of `m`; fields missing in `m` come from `fallback` when given.
core::Propulsion read_propulsion(const Map& m, const core::Propulsion* fallback) {
  core::Propulsion p;
  // Required unless a fallback is given; `optional_default` makes a field optional anyway.
  auto read = [&](const std::string& key, double fb_value, std::optional<double> optional_default = {}) {
    if (m.has(key)) return m.number(key);
    if (fallback != nullptr) return fb_value;
    if (optional_default) return *optional_default;
    return m.number(key);  // reports the missing field
  };
  p.c_f_Ns2 = read("c_f_Ns2", fallback ? fallback->c_f_Ns2 : 0.0);
  require_within(p.c_f_Ns2, kThrustCoefficient, m.where("c_f_Ns2"), "thrust coefficient");
  p.c_tau_Nms2 = read("c_tau_Nms2", fallback ? fallback->c_tau_Nms2 : 0.0);
  require_within(p.c_tau_Nms2, kDragCoefficient, m.where("c_tau_Nms2"),
                 "drag coefficient (> 0: the spin direction gives its sign)");
  p.min_speed_radps = read("min_speed_radps", fallback ? fallback->min_speed_radps : 0.0, 0.0);
  require_within(p.min_speed_radps, kSpeed, m.where("min_speed_radps"), "min speed (rotors spin one way)");
  p.max_speed_radps = read("max_speed_radps", fallback ? fallback->max_speed_radps : 0.0);
  require(p.max_speed_radps > p.min_speed_radps, m.where("max_speed_radps"),
          "must be above min_speed_radps (" + fmt(p.min_speed_radps) + "), got " + fmt(p.max_speed_radps));
  require_within(p.max_speed_radps, kSpeed, m.where("max_speed_radps"), "max speed");
  p.time_constant_s = read("time_constant_s", fallback ? fallback->time_constant_s : 0.005, 0.005);
  require_within(p.time_constant_s, kTimeConstant, m.where("time_constant_s"), "motor time constant");
  return p;
}

// ---- generators -------------------------------------------------------------------

const std::vector<std::string>& geometry_keys(const std::string& type) {
  static const std::vector<std::string> hex = {"type",         "alpha_deg",        "beta_deg",   "gamma_deg",
                                               "arm_length_m", "coaxial_offset_m", "rotor1_spin"};
  static const std::vector<std::string> tilted = {"type", "n", "phi_deg", "alpha_deg", "beta_deg", "arm_length_m", "rotor1_spin"};
  static const std::vector<std::string> dual = {"type", "alpha_deg", "beta_deg", "arm_length_m", "rotor1_spin"};
  static const std::vector<std::string> none;
  if (type == "hexarotor") return hex;
  if (type == "tilted_multirotor") return tilted;
  if (type == "dual_tilt_hexarotor") return dual;
  return none;
}

// Sets one numeric geometry key; returns an error text when the value is out of range.
std::optional<std::string> apply_geometry(Geometry& g, const std::string& key, double v) {
  auto tilt = [&](double& target) -> std::optional<std::string> {
    if (std::abs(v) > 90.0) return "tilt angle must be within [-90, 90] deg, got " + fmt(v);
    target = v * kDeg;
    return std::nullopt;
  };
  auto arrangement = [&](double& target) -> std::optional<std::string> {
    if (v < 0.0 || v > 60.0) return "arrangement angle must be within [0, 60] deg, got " + fmt(v);
    target = v * kDeg;
    return std::nullopt;
  };
  auto arm = [&](double& target) -> std::optional<std::string> {
    if (!within(v, kLength)) return "arm length must be within " + range_text(kLength) + ", got " + fmt(v);
    target = v;
    return std::nullopt;
  };
  return std::visit(
      [&](auto& geo) -> std::optional<std::string> {
        using T = std::decay_t<decltype(geo)>;
        if (key == "alpha_deg") return tilt(geo.alpha_rad);
        if (key == "beta_deg") return tilt(geo.beta_rad);
        if (key == "arm_length_m") return arm(geo.arm_length_m);
        if constexpr (std::is_same_v<T, core::HexarotorGeometry>) {
          if (key == "gamma_deg") return arrangement(geo.gamma_rad);
          if (key == "coaxial_offset_m") {
            if (!within(v, kPosition)) return "coaxial offset must be within " + range_text(kPosition) + ", got " + fmt(v);
            geo.coaxial_offset_m = v;
            return std::nullopt;
          }
        }
        if constexpr (std::is_same_v<T, core::TiltedMultirotorGeometry>) {
          if (key == "phi_deg") return arrangement(geo.phi_rad);
          if (key == "n") {
            if (v < 1.0 || v > 16.0 || v != std::floor(v)) {
              return "rotor count must be a whole number from 1 to 16, got " + fmt(v);
            }
            geo.n = static_cast<int>(v);
            return std::nullopt;
          }
        }
        return "not a parameter of this generator";
      },
      g);
}

std::vector<core::Rotor> generate(const Generator& gen) {
  return std::visit(
      [&](const auto& geo) {
        using T = std::decay_t<decltype(geo)>;
        if constexpr (std::is_same_v<T, core::HexarotorGeometry>) {
          return core::make_hexarotor(geo, gen.propulsion);
        } else if constexpr (std::is_same_v<T, core::TiltedMultirotorGeometry>) {
          return core::make_tilted_multirotor(geo, gen.propulsion);
        } else {
          return core::make_dual_tilt_hexarotor(geo, gen.propulsion);
        }
      },
      gen.geometry);
}

Generator read_generator(const YAML::Node& node, const std::string& source, const core::Propulsion& prop) {
  if (!node.IsMap()) fail({source, node.Mark(), "generator"}, "expected a mapping with a 'type'");
  const YAML::Node type_node = node["type"];
  if (!type_node.IsDefined() || !type_node.IsScalar()) {
    fail({source, node.Mark(), "generator.type"}, "missing (required): one of hexarotor, tilted_multirotor, dual_tilt_hexarotor");
  }
  const std::string type = type_node.as<std::string>();
  const auto& keys = geometry_keys(type);
  if (keys.empty()) {
    fail({source, type_node.Mark(), "generator.type"},
         "unknown generator '" + type + "' (known: hexarotor, tilted_multirotor, dual_tilt_hexarotor)");
  }
  const Map m(node, source, "generator", keys);
  Generator gen;
  gen.propulsion = prop;
  // Family defaults follow the papers: seed 000 and seed 003 rotor 1 is CW, the thesis' CCW.
  if (type == "hexarotor") gen.geometry = core::HexarotorGeometry{};
  if (type == "tilted_multirotor") gen.geometry = core::TiltedMultirotorGeometry{};
  if (type == "dual_tilt_hexarotor") gen.geometry = core::DualTiltHexarotorGeometry{};
  m.get("arm_length_m");  // required; the angles default to 0
  if (type == "tilted_multirotor") m.get("n");
  for (const std::string& key : keys) {
    if (key == "type" || key == "rotor1_spin" || !m.has(key)) continue;
    const double v = m.number(key);
    if (auto err = apply_geometry(gen.geometry, key, v)) fail(m.where(key), *err);
  }
  if (m.has("rotor1_spin")) {
    const core::SpinDirection s = spin_from(m, "rotor1_spin");
    std::visit([&](auto& geo) { geo.rotor1_spin = s; }, gen.geometry);
  }
  return gen;
}

// ---- explicit rotors ------------------------------------------------------------------

std::string vec3_text(const Eigen::Vector3d& v) { return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]"; }

// The unit spin axis of a rotor. Any non-zero finite direction is accepted, however long or
// short: it is scaled by its largest component before normalising, so [0, 1e308, 1e308]
// does not overflow to a zero norm and [0, 0, 1e-300] does not underflow.
Eigen::Vector3d unit_axis(const Map& m, const std::string& key) {
  const Eigen::Vector3d axis = m.vec3(key);  // finite components
  const double scale = axis.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) {
    const YAML::Node n = m.get(key);
    fail(m.where(key), "spin axis must be non-zero, got [" + n[0].Scalar() + ", " + n[1].Scalar() + ", " + n[2].Scalar() + "]");
  }
  const Eigen::Vector3d scaled = axis / scale;  // largest |component| exactly 1
  return scaled / scaled.norm();
}

std::vector<core::Rotor> read_rotors(const YAML::Node& node, const std::string& source, const core::Propulsion* defaults) {
  if (!node.IsSequence() || node.size() == 0) {
    fail({source, node.Mark(), "rotors"}, "expected a non-empty list of rotors");
  }
  if (node.size() > 16) fail({source, node.Mark(), "rotors"}, "at most 16 rotors, got " + std::to_string(node.size()));
  std::vector<std::string> keys = {"position_m", "axis", "spin"};
  keys.insert(keys.end(), kPropulsionKeys.begin(), kPropulsionKeys.end());
  std::vector<core::Rotor> rotors;
  for (size_t i = 0; i < node.size(); ++i) {
    const Map m(node[i], source, "rotors[" + std::to_string(i) + "]", keys);
    core::Rotor r;
    r.p_B_m = m.vec3("position_m");
    require(
        r.p_B_m.cwiseAbs().maxCoeff() <= kPosition.hi, m.where("position_m"),
        "every coordinate must be within [-" + fmt(kPosition.hi) + ", " + fmt(kPosition.hi) + "] m, got " + vec3_text(r.p_B_m));
    r.z_B = unit_axis(m, "axis");
    r.spin = spin_from(m, "spin");
    const core::Propulsion p = read_propulsion(m, defaults);
    r.c_f_Ns2 = p.c_f_Ns2;
    r.c_tau_Nms2 = p.c_tau_Nms2;
    r.min_speed_radps = p.min_speed_radps;
    r.max_speed_radps = p.max_speed_radps;
    r.time_constant_s = p.time_constant_s;
    rotors.push_back(r);
  }
  return rotors;
}

Eigen::Matrix3d read_inertia(const Map& top) {
  const YAML::Node n = top.get("inertia_kgm2");
  const Where w = top.where("inertia_kgm2");
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  const auto item = [&](const YAML::Node& x, const std::string& suffix) {
    return Map::to_number(x, {top.source(), x.Mark(), w.field + suffix});
  };
  if (n.IsSequence() && n.size() == 3 && n[0].IsScalar()) {
    for (int i = 0; i < 3; ++i) J(i, i) = item(n[i], "[" + std::to_string(i) + "]");
  } else if (n.IsSequence() && n.size() == 3) {
    for (int i = 0; i < 3; ++i) {
      if (!n[i].IsSequence() || n[i].size() != 3) fail(w, "expected [Jxx, Jyy, Jzz] or a 3x3 list of lists");
      for (int j = 0; j < 3; ++j) J(i, j) = item(n[i][j], "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
  } else {
    fail(w, "expected [Jxx, Jyy, Jzz] or a 3x3 list of lists");
  }
  require((J - J.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * J.cwiseAbs().maxCoeff(), w, "inertia matrix must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
  require(eig.eigenvalues().minCoeff() > 0.0, w,
          "inertia must be positive definite, smallest eigenvalue " + fmt(eig.eigenvalues().minCoeff()));
  require(eig.eigenvalues().minCoeff() >= kInertia.lo && eig.eigenvalues().maxCoeff() <= kInertia.hi, w,
          "principal moments of inertia must be within " + range_text(kInertia) + ", got " + vec3_text(eig.eigenvalues()));
  return J;
}

// A gain: one positive number for all three axes, or [x, y, z].
Eigen::Vector3d read_gain(const Map& m, const std::string& key, const Eigen::Vector3d& fallback) {
  if (!m.has(key)) return fallback;
  const YAML::Node n = m.get(key);
  Eigen::Vector3d k = n.IsSequence() ? m.vec3(key) : Eigen::Vector3d::Constant(m.number(key));
  require(k.minCoeff() > 0.0, m.where(key), "gains must be > 0, got " + fmt(k.minCoeff()));
  require(k.maxCoeff() <= kGainMax, m.where(key), "gains must be at most " + fmt(kGainMax) + ", got " + fmt(k.maxCoeff()));
  return k;
}

core::ControllerConfig read_controller(const Map& top, const core::Airframe& af) {
  core::ControllerConfig c;
  c.gains = core::default_gains(af);
  if (!top.has("controller")) return c;
  const Map m(top.get("controller"), top.source(), "controller", {"law", "k_p", "k_v", "k_R", "k_omega"});
  c.gains.k_p = read_gain(m, "k_p", c.gains.k_p);
  c.gains.k_v = read_gain(m, "k_v", c.gains.k_v);
  c.gains.k_R = read_gain(m, "k_R", c.gains.k_R);
  c.gains.k_omega = read_gain(m, "k_omega", c.gains.k_omega);
  if (m.has("law")) {
    const std::string law = m.text("law");
    if (law == "auto")
      c.law = core::ControlLawChoice::kAuto;
    else if (law == "static_hover")
      c.law = core::ControlLawChoice::kStaticHover;
    else if (law == "full_pose")
      c.law = core::ControlLawChoice::kFullPose;
    else
      fail(m.where("law"), "expected auto, static_hover or full_pose, got '" + law + "'");
  }
  return c;
}

core::FailsafeConfig read_failsafe(const Map& top) {
  core::FailsafeConfig c;
  if (!top.has("failsafe")) return c;
  const Map m(top.get("failsafe"), top.source(), "failsafe", {"stop_opposite", "hold_position_on_failure", "allocation"});
  if (m.has("stop_opposite")) c.stop_opposite = read_stop_opposite(m, "stop_opposite");
  if (m.has("allocation")) c.allocation = read_allocation(m, "allocation");
  if (m.has("hold_position_on_failure")) c.hold_position_on_failure = m.get("hold_position_on_failure").as<bool>();
  return c;
}

AirframeFile parse(const YAML::Node& root, const std::string& source) {
  const Map top(root, source, "",
                {"name", "description", "mass_kg", "inertia_kgm2", "gravity_mps2", "propulsion", "generator", "rotors",
                 "controller", "failsafe"});
  AirframeFile out;
  out.source = source;
  core::Airframe& af = out.airframe;
  af.name = top.has("name") ? top.text("name") : fs::path(source).stem().string();
  af.description = top.has("description") ? top.text("description") : "";
  af.mass_kg = top.number("mass_kg");
  require_within(af.mass_kg, kMass, top.where("mass_kg"), "mass");
  af.J_B_kgm2 = read_inertia(top);
  af.gravity_mps2 = top.number_or("gravity_mps2", 9.81);
  require_within(af.gravity_mps2, kGravity, top.where("gravity_mps2"), "gravity");

  const bool has_gen = top.has("generator"), has_rotors = top.has("rotors");
  if (has_gen == has_rotors) {
    fail(top.where(has_gen ? "rotors" : "generator"),
         "give exactly one of 'generator' (a family) or 'rotors' (an explicit list)");
  }
  std::optional<core::Propulsion> prop;
  if (top.has("propulsion")) {
    prop = read_propulsion(Map(top.get("propulsion"), source, "propulsion", kPropulsionKeys), nullptr);
  }
  if (has_gen) {
    if (!prop) fail(top.where("propulsion"), "missing (required with a generator)");
    out.generator = read_generator(top.get("generator"), source, *prop);
    af.rotors = generate(*out.generator);
  } else {
    af.rotors = read_rotors(top.get("rotors"), source, prop ? &*prop : nullptr);
  }
  out.controller = read_controller(top, af);
  out.failsafe = read_failsafe(top);
  return out;
}

AirframeFile load(const std::string& source, const std::function<YAML::Node()>& loader) {
  YAML::Node root;
  try {
    root = loader();
  } catch (const YAML::BadFile&) {
    throw ConfigError(source + ": cannot open the airframe file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw ConfigError(source + ": the airframe file is empty");
  try {
    return parse(root, source);
  } catch (const YAML::Exception& e) {  // e.g. a non-scalar where a key was expected
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace

const char* family_name(const Geometry& g) {
  switch (g.index()) {
    case 0: return "hexarotor";
    case 1: return "tilted_multirotor";
    default: return "dual_tilt_hexarotor";
  }
}

AirframeFile load_airframe_file(const std::string& path) {
  if (fs::is_directory(path)) throw ConfigError(path + ": is a directory, not an airframe file");
  return load(path, [&] { return YAML::LoadFile(path); });
}

AirframeFile load_airframe_text(const std::string& yaml_text, const std::string& source) {
  return load(source, [&] { return YAML::Load(yaml_text); });
}

std::string resolve_airframe(const std::string& name_or_path, const std::string& airframes_dir) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".yaml" ||
                               fs::path(name_or_path).extension() == ".yml";
  if (looks_like_path) return name_or_path;
  const fs::path candidate = fs::path(airframes_dir) / (name_or_path + ".yaml");
  if (fs::exists(candidate)) return candidate.string();
  std::vector<std::string> names;
  if (fs::is_directory(airframes_dir)) {
    for (const auto& e : fs::directory_iterator(airframes_dir)) {
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  throw ConfigError("unknown airframe '" + name_or_path + "' (shipped in " + airframes_dir + ": " + join(names) +
                    "; or give a path to a .yaml file)");
}

std::string generator_parameter_key(const std::string& key) {
  if (key == "alpha" || key == "beta" || key == "gamma" || key == "phi") return key + "_deg";
  if (key == "l" || key == "arm_length") return "arm_length_m";
  return key;
}

void set_generator_parameter(AirframeFile& af, const std::string& key, double value) {
  if (!af.generator) throw ConfigError(af.source + ": has an explicit rotor list, no generator parameters to set");
  const std::string k = generator_parameter_key(key);
  const auto& keys = geometry_keys(family_name(af.generator->geometry));
  if (k == "type" || k == "rotor1_spin" || std::find(keys.begin(), keys.end(), k) == keys.end()) {
    throw ConfigError("'" + key + "' is not a numeric parameter of the " + family_name(af.generator->geometry) + " generator (" +
                      join(keys) + ")");
  }
  if (!std::isfinite(value)) throw ConfigError("parameter '" + key + "' must be finite");
  if (auto err = apply_geometry(af.generator->geometry, k, value)) {
    throw ConfigError("parameter '" + k + "' = " + fmt(value) + ": " + *err);
  }
  af.airframe.rotors = generate(*af.generator);
}

}  // namespace hil::config
