#include "hil/ground_station/ground_station.hpp"
#include "node_main.hpp"

int main(int argc, char** argv) {
  return hil::nodes::node_main(
      argc, argv,
      {"hil-ground-station", "hil-ground-station: records every topic of the run into RUN/run.hlog", hil::ground_station::run_ground_station});
}
