#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>

#include "hil/core/controller.hpp"
#include "hil/virtual_esc/esc_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hil-virtual-esc: one DroneCAN ESC (motor + propeller) on a SocketCAN interface", "hil-virtual-esc"};
  std::string config_path;
  int rotor = -1;
  app.add_option("--run-config", config_path, "The run's config.yaml (written by hil fly)")->required();
  bool all_rotors = false;
  auto* one = app.add_option("--rotor", rotor, "0-based rotor index served by this ESC");
  auto* all = app.add_flag("--all-rotors", all_rotors,
                           "Serve every rotor in this one process (own node id, socket and motor wiring each)");
  one->excludes(all);
  all->excludes(one);
  bool unwired = false;
  app.add_flag("--unwired", unwired,
               "No motor wiring to the plant: the ESC stands for a real or foreign one, and the plant flies its rotor(s) on "
               "the esc.Status it reports (the run configuration must list them in unwired_rotors)");
  bool restarted = false;
  app.add_flag("--restarted", restarted, "Restarted during a run (drills): the motor starts at rest, not at hover speed");
  try {
    app.parse(argc, argv);
    if (!all_rotors && rotor < 0) throw CLI::RequiredError("--rotor or --all-rotors");
    if (all_rotors && restarted) throw CLI::ValidationError("--restarted", "restarts one ESC: give --rotor");
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::signal(SIGINT, [](int) { hil::nodes::g_stop = true; });
  std::signal(SIGTERM, [](int) { hil::nodes::g_stop = true; });
  try {
    hil::config::RunConfig rc = hil::config::load_run_config(config_path);
    if (unwired) {
      rc.unwired_rotors.clear();
      for (int i = 0; i < hil::core::kMaxRotors; ++i) rc.unwired_rotors.push_back(i);
    }
    if (all_rotors) return hil::can::run_esc_group(rc, hil::nodes::g_stop, std::cout);
    return hil::can::run_esc_node(rc, rotor, restarted, hil::nodes::g_stop, std::cout);
  } catch (const std::exception& e) {
    std::cerr << "hil-virtual-esc: error: " << e.what() << "\n";
    return 2;
  }
}
