// `hil drill [FILE|NAME]`: a fault drill (docs/drills.md): fly the drill's airframe, carry out
// its fault schedule, and report detection, peak error, recovery and the verdict.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "controller_option.hpp"
#include "esc_wiring_option.hpp"
#include "security_command.hpp"
#include "view_command.hpp"

namespace hil::cli {

struct DrillOptions {
  std::string drill = "tilt-hex-rotor1";
  std::string run_dir;
  std::string runs_root = "runs";
  std::string wiring;      // "", "hil", "sil": override the drill file's
  std::string expect;      // exit 1 unless the verdict is this
  std::int64_t seed = -1;  // -1: the drill file's
  bool quiet = false;
  bool in_process = false;  // the nodes in this process (launch/in_process.hpp), not over DDS
  bool realtime_anyway = false;  // a real-time HIL drill in the vcan sandbox: run anyway
  std::string can_iface = "vcan0";
  ViewRequest view;  // --view [PORT]
  SecureRun secure;  // --secure
  ControllerOption controller;  // --controller: over the drill file's
  EscWiringOption escs;          // --unwired, --foreign-escs
  std::vector<std::string> argv;
};

void add_drill_command(CLI::App& app, DrillOptions& opts);
int run_drill(const DrillOptions& opts, const std::string& airframes_dir, const std::string& drills_dir);

}  // namespace hil::cli
