#include "hil/config/airframe_file.hpp"

#include <yaml-cpp/yaml.h>

#include "fault_yaml.hpp"
#include "yaml_fields.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <utility>
#include <vector>

namespace hil::config {

namespace {

using namespace detail;
namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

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
// What is wrong with `v` as `what` ("" if it is within the limit).
std::string outside(double v, const Limit& l, const std::string& what) {
  return unless(v >= l.lo && v <= l.hi, what + " must be within " + range_text(l) + ", got " + fmt(v));
}
// The number at `key` (`fallback` when absent, if given), within `l`.
double number_in(const Map& m, const char* key, const Limit& l, const std::string& what, std::optional<double> fallback = {}) {
  const double v = fallback ? m.number_or(key, *fallback) : m.number(key);
  if (const std::string why = outside(v, l, what); !why.empty()) fail(m.where(key), why);
  return v;
}
// A number row's check that the value is within `l`.
template <class S>
std::function<std::string(double, const S&)> in(const Limit& l, std::string what) {
  return [l, what](double v, const S&) { return outside(v, l, what); };
}

// While the file is read: the airframe file, and the top-level propulsion its rotors share.
struct Parsed {
  AirframeFile file;
  std::optional<core::Propulsion> propulsion;
  core::Airframe& af() { return file.airframe; }
};
using Row = Field<Parsed>;

// ---- propulsion ---------------------------------------------------------------------------

// The propulsion keys, in `propulsion:` (S = core::Propulsion) and in each explicit rotor
// (S = core::Rotor, the same member names). `required`: c_f, c_tau and the max speed must be
// given; otherwise the struct's values (the top-level propulsion) stand for a missing key.
template <class S>
std::vector<Field<S>> propulsion_fields(bool required) {
  const IfAbsent need = required ? IfAbsent::kFail : IfAbsent::kCheckDefault;
  return {
      number("c_f_Ns2", &S::c_f_Ns2, in<S>(kThrustCoefficient, "thrust coefficient"), need),
      number("c_tau_Nms2", &S::c_tau_Nms2, in<S>(kDragCoefficient, "drag coefficient (> 0: the spin direction gives its sign)"), need),
      number("min_speed_radps", &S::min_speed_radps, in<S>(kSpeed, "min speed (rotors spin one way)"), IfAbsent::kCheckDefault),
      number(
          "max_speed_radps", &S::max_speed_radps,
          [](double v, const S& p) {
            if (!(v > p.min_speed_radps))
              return "must be above min_speed_radps (" + fmt(p.min_speed_radps) + "), got " + fmt(v);
            return outside(v, kSpeed, "max speed");
          },
          need),
      number("time_constant_s", &S::time_constant_s, in<S>(kTimeConstant, "motor time constant"), IfAbsent::kCheckDefault),
  };
}

// `propulsion:`, shared by the generator's rotors and the defaults of explicit ones.
void read_propulsion(const Map& top, const char* key, Parsed& p) {
  if (!top.has(key)) return;
  p.propulsion.emplace();
  read_fields(top.get(key), top.source(), key, propulsion_fields<core::Propulsion>(true), *p.propulsion);
}

// ---- generators ---------------------------------------------------------------------------

// The generator families as written in the files, in the order of the Geometry variant.
constexpr std::array<const char*, std::variant_size_v<Geometry>> kFamilies = {"hexarotor", "tilted_multirotor",
                                                                              "dual_tilt_hexarotor"};

// The family named `type`, with its geometry's defaults (rotor 1 is CW in seed 000 and seed
// 003, CCW in the thesis); none for an unknown name.
std::optional<Geometry> family_named(const std::string& type) {
  std::optional<Geometry> g;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((type == kFamilies[I] ? (void)g.emplace(std::in_place_index<I>) : void()), ...);
  }(std::make_index_sequence<kFamilies.size()>{});
  return g;
}

std::string set_tilt(double& rad, double deg) {
  if (std::abs(deg) > 90.0) return "tilt angle must be within [-90, 90] deg, got " + fmt(deg);
  rad = deg * kDeg;
  return "";
}
std::string set_arrangement(double& rad, double deg) {
  if (deg < 0.0 || deg > 60.0) return "arrangement angle must be within [0, 60] deg, got " + fmt(deg);
  rad = deg * kDeg;
  return "";
}
std::string set_within(double& target, double v, const Limit& l, const std::string& what) {
  const std::string why = outside(v, l, what);
  if (why.empty()) target = v;
  return why;
}

// One numeric generator parameter: its key, whether the file must give it, and how a value is
// checked and set (returns what is wrong, "" when set). Used by the file and by sweeps.
template <class G>
struct Param {
  const char* key;
  bool required;
  std::string (*set)(G&, double);
};

// Seed 000 eqs. 31-33.
std::vector<Param<core::HexarotorGeometry>> params(const core::HexarotorGeometry&) {
  using G = core::HexarotorGeometry;
  return {{"alpha_deg", false, [](G& g, double v) { return set_tilt(g.alpha_rad, v); }},
          {"beta_deg", false, [](G& g, double v) { return set_tilt(g.beta_rad, v); }},
          {"gamma_deg", false, [](G& g, double v) { return set_arrangement(g.gamma_rad, v); }},
          {"arm_length_m", true, [](G& g, double v) { return set_within(g.arm_length_m, v, kLength, "arm length"); }},
          {"coaxial_offset_m", false, [](G& g, double v) { return set_within(g.coaxial_offset_m, v, kPosition, "coaxial offset"); }}};
}

// Thesis eqs. 2.3-2.4.
std::vector<Param<core::TiltedMultirotorGeometry>> params(const core::TiltedMultirotorGeometry&) {
  using G = core::TiltedMultirotorGeometry;
  return {{"n", true,
           [](G& g, double v) {
             if (v < 1.0 || v > 16.0 || v != std::floor(v)) return "rotor count must be a whole number from 1 to 16, got " + fmt(v);
             g.n = static_cast<int>(v);
             return std::string();
           }},
          {"phi_deg", false, [](G& g, double v) { return set_arrangement(g.phi_rad, v); }},
          {"alpha_deg", false, [](G& g, double v) { return set_tilt(g.alpha_rad, v); }},
          {"beta_deg", false, [](G& g, double v) { return set_tilt(g.beta_rad, v); }},
          {"arm_length_m", true, [](G& g, double v) { return set_within(g.arm_length_m, v, kLength, "arm length"); }}};
}

// Seed 003 eq. 4.
std::vector<Param<core::DualTiltHexarotorGeometry>> params(const core::DualTiltHexarotorGeometry&) {
  using G = core::DualTiltHexarotorGeometry;
  return {{"alpha_deg", false, [](G& g, double v) { return set_tilt(g.alpha_rad, v); }},
          {"beta_deg", false, [](G& g, double v) { return set_tilt(g.beta_rad, v); }},
          {"arm_length_m", true, [](G& g, double v) { return set_within(g.arm_length_m, v, kLength, "arm length"); }}};
}

// `generator:` of family G: its type (read before, it chose the table), its parameters and
// the spin of rotor 1.
template <class G>
std::vector<Field<G>> generator_fields() {
  std::vector<Field<G>> rows = {{"type", [](const Map&, const char*, G&) {}}};
  for (const Param<G>& p : params(G{})) {
    rows.push_back({p.key, [p](const Map& m, const char* k, G& g) {
                      if (!p.required && !m.has(k)) return;
                      if (const std::string why = p.set(g, m.number(k)); !why.empty()) fail(m.where(k), why);
                    }});
  }
  rows.push_back(choice("rotor1_spin", &G::rotor1_spin, spin_from));
  return rows;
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

// `generator:` with the top-level propulsion: exactly one of it and `rotors:` is given.
void read_generator(const Map& top, const char* key, Parsed& p) {
  if (top.has(key) == top.has("rotors")) {
    fail(top.where(top.has(key) ? "rotors" : key), "give exactly one of 'generator' (a family) or 'rotors' (an explicit list)");
  }
  if (!top.has(key)) return;
  if (!p.propulsion) fail(top.where("propulsion"), "missing (required with a generator)");
  const YAML::Node node = top.get(key);
  const std::string known = join({kFamilies.begin(), kFamilies.end()});
  if (!node.IsMap()) fail(top.where(key), "expected a mapping with a 'type'");
  const YAML::Node type = node["type"];
  if (!type.IsDefined() || !type.IsScalar()) fail({top.source(), node.Mark(), "generator.type"}, "missing (required): one of " + known);
  std::optional<Geometry> geometry = family_named(type.as<std::string>());
  if (!geometry) {
    fail({top.source(), type.Mark(), "generator.type"}, "unknown generator '" + type.as<std::string>() + "' (known: " + known + ")");
  }
  std::visit([&](auto& g) { read_fields(node, top.source(), key, generator_fields<std::decay_t<decltype(g)>>(), g); }, *geometry);
  p.file.generator = Generator{*geometry, *p.propulsion};
  p.af().rotors = generate(*p.file.generator);
}

// ---- explicit rotors ----------------------------------------------------------------------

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

// One entry of `rotors:`; its propulsion keys may be left to the top-level `propulsion:`.
std::vector<Field<core::Rotor>> rotor_fields(bool propulsion_required) {
  using R = core::Rotor;
  std::vector<Field<R>> rows = {
      {"position_m",
       [](const Map& m, const char* k, R& r) {
         r.p_B_m = m.vec3(k);
         require(r.p_B_m.cwiseAbs().maxCoeff() <= kPosition.hi, m.where(k),
                 "every coordinate must be within [-" + fmt(kPosition.hi) + ", " + fmt(kPosition.hi) + "] m, got " +
                     vec3_text(r.p_B_m));
       }},
      {"axis", [](const Map& m, const char* k, R& r) { r.z_B = unit_axis(m, k); }},
      choice("spin", &R::spin, spin_from, true),
  };
  for (Field<R>& f : propulsion_fields<R>(propulsion_required)) rows.push_back(std::move(f));
  return rows;
}

void read_rotors(const Map& top, const char* key, Parsed& p) {
  if (!top.has(key)) return;
  const YAML::Node node = top.get(key);
  if (!node.IsSequence() || node.size() == 0) fail(top.where(key), "expected a non-empty list of rotors");
  if (node.size() > 16) fail(top.where(key), "at most 16 rotors, got " + std::to_string(node.size()));
  const std::vector<Field<core::Rotor>> fields = rotor_fields(!p.propulsion);
  for (std::size_t i = 0; i < node.size(); ++i) {
    core::Rotor r;
    if (p.propulsion) core::set_propulsion(r, *p.propulsion);  // the defaults of its propulsion keys
    read_fields(node[i], top.source(), std::string(key) + "[" + std::to_string(i) + "]", fields, r);
    p.af().rotors.push_back(r);
  }
}

// ---- mass properties, controller, failsafe -------------------------------------------------

Eigen::Matrix3d read_inertia(const Map& top, const char* key) {
  const YAML::Node n = top.get(key);
  const Where w = top.where(key);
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

// A gain: one positive number for all three axes, or [x, y, z]; absent: the default gain.
Field<core::ControllerConfig> gain(const char* key, Eigen::Vector3d core::ControllerGains::*member) {
  return {key, [member](const Map& m, const char* k, core::ControllerConfig& c) {
            if (!m.has(k)) return;
            const Eigen::Vector3d g = m.get(k).IsSequence() ? m.vec3(k) : Eigen::Vector3d::Constant(m.number(k));
            require(g.minCoeff() > 0.0, m.where(k), "gains must be > 0, got " + fmt(g.minCoeff()));
            require(g.maxCoeff() <= kGainMax, m.where(k), "gains must be at most " + fmt(kGainMax) + ", got " + fmt(g.maxCoeff()));
            c.gains.*member = g;
          }};
}

core::ControlLawChoice read_law(const Map& m, const std::string& key) {
  const std::string law = m.text(key);
  if (law == "auto") return core::ControlLawChoice::kAuto;
  if (law == "static_hover") return core::ControlLawChoice::kStaticHover;
  if (law == "full_pose") return core::ControlLawChoice::kFullPose;
  fail(m.where(key), "expected auto, static_hover or full_pose, got '" + law + "'");
}

// `controller:`; gains not given are core::default_gains of the airframe read so far.
void read_controller(const Map& top, const char* key, Parsed& p) {
  using C = core::ControllerConfig;
  p.file.controller.gains = core::default_gains(p.af());
  if (!top.has(key)) return;
  const std::vector<Field<C>> fields = {
      {"law", [](const Map& m, const char* k, C& c) { if (m.has(k)) c.law = read_law(m, k); }},
      gain("k_p", &core::ControllerGains::k_p),
      gain("k_v", &core::ControllerGains::k_v),
      gain("k_R", &core::ControllerGains::k_R),
      gain("k_omega", &core::ControllerGains::k_omega),
  };
  read_fields(top.get(key), top.source(), key, fields, p.file.controller);
}

// The airframe file's keys (docs/airframes.md), in the order they are read: a row may use the
// rows before it (the rotors use the propulsion; the default gains use mass and rotors).
// `failsafe:`: what the controller does on a rotor loss.
void read_failsafe(const Map& top, const char* key, Parsed& p) {
  using F = core::FailsafeConfig;
  if (!top.has(key)) return;
  const std::vector<Field<F>> fields = {
      choice("stop_opposite", &F::stop_opposite, read_stop_opposite),
      boolean("hold_position_on_failure", &F::hold_position_on_failure),
      choice("allocation", &F::allocation, read_allocation),
  };
  read_fields(top.get(key), top.source(), key, fields, p.file.failsafe);
}

std::vector<Row> airframe_fields() {
  return {
      {"name", [](const Map& m, const char* k, Parsed& p) {
         p.af().name = m.has(k) ? m.text(k) : fs::path(p.file.source).stem().string();
       }},
      {"description", [](const Map& m, const char* k, Parsed& p) { if (m.has(k)) p.af().description = m.text(k); }},
      {"mass_kg", [](const Map& m, const char* k, Parsed& p) { p.af().mass_kg = number_in(m, k, kMass, "mass"); }},
      {"inertia_kgm2", [](const Map& m, const char* k, Parsed& p) { p.af().J_B_kgm2 = read_inertia(m, k); }},
      {"gravity_mps2", [](const Map& m, const char* k, Parsed& p) { p.af().gravity_mps2 = number_in(m, k, kGravity, "gravity", 9.81); }},
      {"propulsion", read_propulsion},
      {"generator", read_generator},
      {"rotors", read_rotors},
      {"controller", read_controller},
      {"failsafe", read_failsafe},
  };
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
  Parsed p;
  p.file.source = source;
  try {
    read_fields(root, source, "", airframe_fields(), p);
  } catch (const YAML::Exception& e) {  // e.g. a non-scalar where a key was expected
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return p.file;
}

}  // namespace

const char* family_name(const Geometry& g) { return kFamilies[g.index()]; }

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
  std::visit(
      [&](auto& geo) {
        using G = std::decay_t<decltype(geo)>;
        const std::vector<Param<G>> ps = params(geo);
        const auto p = std::find_if(ps.begin(), ps.end(), [&](const Param<G>& q) { return k == q.key; });
        if (p == ps.end()) {
          std::vector<std::string> keys;
          for (const Field<G>& f : generator_fields<G>()) keys.push_back(f.key);
          throw ConfigError("'" + key + "' is not a numeric parameter of the " + family_name(af.generator->geometry) +
                            " generator (" + join(keys) + ")");
        }
        if (!std::isfinite(value)) throw ConfigError("parameter '" + key + "' must be finite");
        if (const std::string why = p->set(geo, value); !why.empty())
          throw ConfigError("parameter '" + k + "' = " + fmt(value) + ": " + why);
      },
      af.generator->geometry);
  af.airframe.rotors = generate(*af.generator);
}

}  // namespace hil::config
