#include "hil/can/bridge_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  return hil::nodes::node_main(
      argc, argv,
      {"hil-can-bridge", "hil-can-bridge: DDS rotor commands <-> DroneCAN ESCs on SocketCAN", hil::can::run_bridge_node});
}
