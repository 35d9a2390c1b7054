#include "hil/core/controller.hpp"
#include "hil/virtual_esc/esc_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  int rotor = -1;
  bool all_rotors = false, unwired = false, restarted = false;
  const auto options = [&](CLI::App& app) {
    auto* one = app.add_option("--rotor", rotor, "0-based rotor index served by this ESC");
    auto* all = app.add_flag("--all-rotors", all_rotors,
                             "Serve every rotor in this one process (own node id, socket and motor wiring each)");
    one->excludes(all);
    all->excludes(one);
    app.add_flag("--unwired", unwired,
                 "No motor wiring to the plant: the ESC stands for a real or foreign one, and the plant flies its rotor(s) on "
                 "the esc.Status it reports (the run configuration must list them in unwired_rotors)");
    app.add_flag("--restarted", restarted, "Restarted during a run (drills): the motor starts at rest, not at hover speed");
    app.callback([&] {
      if (!all_rotors && rotor < 0) throw CLI::RequiredError("--rotor or --all-rotors");
      if (all_rotors && restarted) throw CLI::ValidationError("--restarted", "restarts one ESC: give --rotor");
    });
  };
  const auto adjust = [&](hil::config::RunConfig& rc) {
    if (!unwired) return;
    rc.unwired_rotors.clear();
    for (int i = 0; i < hil::core::kMaxRotors; ++i) rc.unwired_rotors.push_back(i);
  };
  const auto run = [&](const hil::node::ProcessContext& context) {
    return all_rotors ? hil::can::run_esc_group(context) : hil::can::run_esc_node(context, rotor, restarted);
  };
  return hil::nodes::node_main(
      argc, argv,
      {"hil-virtual-esc", "hil-virtual-esc: one DroneCAN ESC (motor + propeller) on a SocketCAN interface", run, options, adjust});
}
