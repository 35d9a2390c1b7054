// A campaign as data (docs/drills.md): a matrix of drills, airframes x failed rotors (single
// losses, pairs or both) x seeds, run in parallel and compared with the analysis.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hil/config/controller_command.hpp"
#include "hil/config/run_config.hpp"

namespace hil::config {

struct CampaignFile {
  std::string source;
  std::string name;
  std::vector<std::string> airframes;  // resolved paths
  bool single = true;                  // every single rotor
  bool pairs = false;                  // every pair of rotors
  std::vector<std::uint64_t> seeds{1};
  Wiring wiring = Wiring::kSil;
  TimeMode time_mode = TimeMode::kLockstep;
  double duration_s = 8.0;
  double fault_at_s = 2.0;
  int parallel = 2;
  std::optional<core::StopOpposite> stop_opposite;  // none: each airframe's policy
  ControllerCommand controller;  // `controller:`: flies every drill (docs/controller.md)
};

// Throws ConfigError naming the file, line, field and value.
CampaignFile load_campaign_file(const std::string& path, const std::string& airframes_dir);

}  // namespace hil::config
