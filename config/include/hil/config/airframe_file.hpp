// Airframes as data: YAML files validated at load time (docs/airframes.md).
// Every refusal names the file, the line, the field and the offending value.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "hil/core/airframe.hpp"
#include "hil/core/controller.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/core/geometry.hpp"

namespace hil::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Geometry = std::variant<core::HexarotorGeometry, core::TiltedMultirotorGeometry, core::DualTiltHexarotorGeometry>;

// A generator: the family geometry plus the propulsion shared by its rotors.
struct Generator {
  Geometry geometry;
  core::Propulsion propulsion;
};

struct AirframeFile {
  std::string source;  // file path (or a label for in-memory text)
  core::Airframe airframe;
  std::optional<Generator> generator;  // set when the rotors came from a generator
  // The optional `controller:` section; gains not given come from core::default_gains.
  core::ControllerConfig controller;
  // The optional `failsafe:` section: what the controller does on a rotor loss.
  core::FailsafeConfig failsafe;
};

// Family names as written in the files: "hexarotor", "tilted_multirotor", "dual_tilt_hexarotor".
const char* family_name(const Geometry& g);

AirframeFile load_airframe_file(const std::string& path);
AirframeFile load_airframe_text(const std::string& yaml_text, const std::string& source);

// A name without '/' or ".yaml" is looked up as <airframes_dir>/<name>.yaml; anything
// else is a path. Throws ConfigError listing the shipped airframes when nothing matches.
std::string resolve_airframe(const std::string& name_or_path, const std::string& airframes_dir);

// Set one generator parameter by its file name (e.g. "beta_deg", "arm_length_m", "n"),
// validate it as the loader would, and regenerate the rotors. Throws ConfigError.
void set_generator_parameter(AirframeFile& af, const std::string& key, double value);
// The file's name of a generator parameter given as a sweep names it: "beta" -> "beta_deg",
// "l" -> "arm_length_m"; any other name as it is.
std::string generator_parameter_key(const std::string& key);

}  // namespace hil::config
