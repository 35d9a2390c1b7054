#include "hil/plant/plant_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  return hil::nodes::node_main(
      argc, argv,
      {"hil-plant", "hil-plant: Bullet rigid-body plant, motor and sensor models; owns simulation time", hil::plant::run_plant_node});
}
