#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>

#include "hil/virtual_esc/esc_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hil-virtual-esc: one DroneCAN ESC (motor + propeller) on a SocketCAN interface", "hil-virtual-esc"};
  std::string config_path;
  int rotor = -1;
  app.add_option("--run-config", config_path, "The run's config.yaml (written by hil fly)")->required();
  app.add_option("--rotor", rotor, "0-based rotor index served by this ESC")->required();
  bool restarted = false;
  app.add_flag("--restarted", restarted, "Restarted during a run (drills): the motor starts at rest, not at hover speed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::signal(SIGINT, [](int) { hil::nodes::g_stop = true; });
  std::signal(SIGTERM, [](int) { hil::nodes::g_stop = true; });
  try {
    return hil::can::run_esc_node(hil::config::load_run_config(config_path), rotor, restarted, hil::nodes::g_stop, std::cout);
  } catch (const std::exception& e) {
    std::cerr << "hil-virtual-esc: error: " << e.what() << "\n";
    return 2;
  }
}
