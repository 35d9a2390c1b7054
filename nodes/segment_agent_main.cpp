#include <CLI/CLI.hpp>
#include <iostream>

#include "hil/launch/can_segment.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hil-segment-agent: inside the vcan sandbox, starts and signals the CAN segment's processes (bridge, "
               "virtual ESCs, babbler) for the launcher on the host, and reports how they end",
               "hil-segment-agent"};
  std::string address;
  app.add_option("--connect", address, "The launcher's HOST:PORT (in the run's network namespace)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const auto colon = address.rfind(':');
  int port = -1;
  try {
    if (colon != std::string::npos) port = std::stoi(address.substr(colon + 1));
  } catch (const std::exception&) {
  }
  if (port <= 0 || port > 65535) {
    std::cerr << "hil-segment-agent: error: --connect " << address << ": expected HOST:PORT\n";
    return 2;
  }
  return hil::launch::run_segment_agent(address.substr(0, colon), static_cast<std::uint16_t>(port), std::cerr);
}
