#include "node_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/dds/security.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/process.hpp"
#include "hil/node/wiring.hpp"

namespace hil::cli {

namespace fs = std::filesystem;

namespace {
int error(const std::string& msg) {
  std::cerr << "hil node: error: " << msg << "\n";
  return 2;
}
}  // namespace

void add_node_command(CLI::App& app, NodeOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "node",
      "Start one node of a run by hand, here or on another host (docs/multi-host.md): the run's launcher\n"
      "(`hil fly ... --remote NAME,...`) starts the others and waits for it. The node writes its log and\n"
      "stats (the ground station: run.hlog) beside the configuration.");
  cmd->add_option("name", o.name, "controller, can_bridge, ground_station (or plant)")
      ->required()
      ->check(CLI::IsMember({"plant", "controller", "can_bridge", "ground_station"}));
  cmd->add_option("--config", o.config, "The run's config.yaml (copied from the launcher's run directory)")->required();
  cmd->add_option("--domain", o.domain, "DDS domain id (default: the configuration's)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o.profile, "Fast DDS profile for this host's network (see dds/network_profile.xml)");
}

int run_node_command(const NodeOptions& o) {
  config::RunConfig rc;
  try {
    rc = config::load_run_config(o.config);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  }
  const auto n = node::node_named(o.name);
  if (!node::Wiring::of(rc).has(*n)) return error(o.config + ": a " + config::to_string(rc.wiring) + " run has no " + o.name);
  if (!rc.security_dir.empty()) {
    try {
      dds::check_security_files(dds::security_files(rc.security_dir, node::security_identity(*n, rc.wiring)));
    } catch (const std::exception& e) {
      return error(e.what());
    }
  }
  if (!o.profile.empty()) {
    if (!fs::is_regular_file(o.profile)) return error("--profile " + o.profile + ": no such file");
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", fs::absolute(o.profile).c_str(), 1);
  }
  std::string exe = "hil-" + o.name;
  std::replace(exe.begin(), exe.end(), '_', '-');
  exe = launch::executable_dir() + "/" + exe;
  std::vector<std::string> args = {exe, "--run-config", fs::absolute(o.config).string(), "--run-dir",
                                   fs::absolute(o.config).parent_path().string()};
  if (o.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(o.domain)});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // What nodes killed with SIGKILL left in /dev/shm goes first (a node started by hand has no
  // launcher to clean up after it; the next hil run or node does).
  if (const int removed = launch::clean_stale_shm(); removed > 0)
    std::cerr << "hil node: removed " << removed << " stale Fast DDS files from /dev/shm\n";
  std::cerr << "hil node: " << o.name << " of " << fs::absolute(o.config).string() << ", DDS domain "
            << (o.domain >= 0 ? o.domain : static_cast<int>(rc.domain_id)) << (rc.security_dir.empty() ? "" : ", secure") << "\n";
  execv(exe.c_str(), argv.data());
  return error("cannot run " + exe + ": " + std::strerror(errno));
}

}  // namespace hil::cli
