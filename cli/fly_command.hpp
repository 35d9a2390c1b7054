// `hil fly`: start plant, controller and ground station as separate processes over DDS,
// fly a manoeuvre, stop them cleanly and write the run directory.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "controller_option.hpp"
#include "esc_wiring_option.hpp"
#include "security_command.hpp"
#include "view_command.hpp"

namespace hil::cli {

struct FlyOptions {
  std::string airframe;
  std::string manoeuvre;
  std::vector<double> to;  // x,y,z
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double duration_s = 0;  // 0: the manoeuvre's own
  bool realtime = false;
  bool realtime_anyway = false;  // real time where it is known not to hold (the sandbox)
  bool lockstep = false;
  std::uint64_t seed = 1;
  int domain = -1;  // -1: derived from the process id
  std::string run_dir;
  std::string runs_root = "runs";
  bool ideal_sensor = false;
  bool ideal_motors = false;
  bool quiet = false;
  bool no_record = false;  // no ground station, no run log (benchmarks)
  bool in_process = false;  // the nodes in this process (launch/in_process.hpp), not over DDS
  bool hil = false;        // DroneCAN over SocketCAN: bridge + one virtual ESC per rotor
  bool sil = false;
  std::string can_iface = "vcan0";
  ViewRequest view;               // --view [PORT]
  SecureRun secure;               // --secure
  std::vector<std::string> remote;  // --remote: nodes started by hand (hil node)
  std::string profile;              // --profile: the Fast DDS profile of this host's nodes
  ControllerOption controller;      // --controller: the user's own
  EscWiringOption escs;             // --unwired, --foreign-escs
  std::vector<std::string> argv;  // the command line, to re-run inside the vcan sandbox
};

void add_fly_command(CLI::App& app, FlyOptions& opts);

int run_fly(const FlyOptions& opts, const std::string& airframes_dir);

}  // namespace hil::cli
