// `hil node NAME --config RUN/config.yaml`: one node of a run started by hand, on this host or
// another (docs/multi-host.md), for a run whose launcher waits for it (`hil fly --remote`).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hil::cli {

struct NodeOptions {
  std::string name;
  std::string config;
  int domain = -1;      // -1: the configuration's
  std::string profile;  // a Fast DDS profile (dds/network_profile.xml); "": the environment's or the loopback default
};
void add_node_command(CLI::App& app, NodeOptions& o);
int run_node_command(const NodeOptions& o);  // returns only when it cannot start the node

}  // namespace hil::cli
