#include "hil/controller/controller_node.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  return hil::nodes::node_main(argc, argv,
                               {"hil-controller", "hil-controller: geometric static-hover / full-pose controller (thesis ch. 5) over DDS",
                                hil::controller::run_controller_node});
}
