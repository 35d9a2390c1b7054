// A fault drill as data (docs/drills.md): airframe, wiring, time mode, hover point and
// reference, duration, seed, failsafe overrides and the fault schedule. `hil drill FILE`
// turns it into a run configuration.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "hil/config/controller_command.hpp"
#include "hil/config/run_config.hpp"

namespace hil::config {

struct DrillFile {
  std::string source;
  std::string name;
  std::string description;
  std::string airframe;  // resolved path
  Wiring wiring = Wiring::kHil;
  TimeMode time_mode = TimeMode::kLockstep;
  double duration_s = 20.0;
  std::uint64_t seed = 1;
  Eigen::Vector3d start_W_m{0, 0, 1};      // initial hover point
  Eigen::Vector3d reference_W_m{0, 0, 1};  // default: the start
  Eigen::Vector3d reference_rpy_deg = Eigen::Vector3d::Zero();
  bool ideal_sensor = false;
  bool ideal_motors = false;
  std::optional<core::StopOpposite> stop_opposite;  // none: the airframe's policy
  std::optional<bool> hold_position_on_failure;     // none: the airframe's
  std::vector<Fault> faults;  // sorted by time
  ControllerCommand controller;  // `controller:` (docs/controller.md); none: hil-controller
};

// Throws ConfigError naming the file, line, field and value.
DrillFile load_drill_file(const std::string& path, const std::string& airframes_dir);
// Writes `d` as a drill file that load_drill_file reads back into the same struct (the
// airframe as an absolute path; numbers to the last bit; optional keys only when given), the
// comment as its leading `# ...` line. Throws ConfigError naming the path when it cannot write.
void save_drill_file(const DrillFile& d, const std::string& path, const std::string& comment);
// A shipped drill's name (drills/NAME.yaml) or a path.
std::string resolve_drill(const std::string& name_or_path, const std::string& drills_dir);

}  // namespace hil::config
