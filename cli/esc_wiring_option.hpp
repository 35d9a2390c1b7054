// --unwired and --foreign-escs of fly and drill (HIL): ESCs not wired to the plant, flown on
// what they report (docs/dronecan.md "ESCs not wired to the plant").
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::cli {

struct EscWiringOption {
  bool unwired = false;
  std::vector<int> foreign;  // 1-based, as given
};

inline void add_esc_wiring_options(CLI::App* cmd, EscWiringOption& o) {
  cmd->add_flag("--unwired", o.unwired,
                "HIL: no virtual ESC is wired to the plant; every rotor is flown on the esc.Status rpm its ESC\n"
                "reports (the motor model between reports driven by the command), as with real ESCs on a bench");
  cmd->add_option("--foreign-escs", o.foreign,
                  "HIL: rotors (1-based, e.g. 1,4) whose ESC is not ours (a real one, another stack's, a pydronecan\n"
                  "script) at node id esc_node_id_base + rotor - 1: the run starts no virtual ESC for them and\n"
                  "flies them on their telemetry; they must answer GetNodeInfo and send esc.Status")
      ->delimiter(',');
}

// The options into `rc` for an airframe of n_rotors: "" or what is wrong, naming the option.
inline std::string apply_esc_wiring_option(const EscWiringOption& o, int n_rotors, config::RunConfig& rc) {
  if ((o.unwired || !o.foreign.empty()) && rc.wiring != config::Wiring::kHil)
    return std::string(o.unwired ? "--unwired" : "--foreign-escs") + ": ESCs are on the CAN bus: needs HIL (--hil)";
  for (const int r : o.foreign) {
    if (r < 1 || r > n_rotors)
      return "--foreign-escs " + std::to_string(r) + ": the airframe has rotors 1 to " + std::to_string(n_rotors);
    rc.foreign_escs.push_back(r - 1);
  }
  if (o.unwired) {
    rc.unwired_rotors.clear();
    for (int i = 0; i < n_rotors; ++i) rc.unwired_rotors.push_back(i);
  }
  return config::foreign_esc_conflict(rc);
}

}  // namespace hil::cli
