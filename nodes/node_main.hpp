// The shared main() of the hil node processes: `hil-<node> --run-config RUN/config.yaml`.
// The run is loaded once (configuration, airframe, analysis) and handed to the node's run
// function. SIGINT/SIGTERM ask the node to stop cleanly; configuration errors exit with
// status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include "hil/config/loaded_run.hpp"
#include "hil/node/node.hpp"

namespace hil::nodes {

inline std::atomic<bool> g_stop{false};

struct NodeProgram {
  const char* name;
  const char* description;
  std::function<int(const node::ProcessContext&)> run;
  std::function<void(CLI::App&)> options = nullptr;          // the program's own options
  std::function<void(config::RunConfig&)> adjust = nullptr;  // by those options, before the run is loaded
};

inline int node_main(int argc, char** argv, const NodeProgram& program) {
  CLI::App app{program.description, program.name};
  std::string config_path, run_dir;
  int domain = -1, participant_id = -1, progress_fd = -1;
  app.add_option("--run-config", config_path, "The run's config.yaml (written by hil fly)")->required();
  app.add_option("--domain", domain, "DDS domain id, instead of the configuration's (hil node)")->check(CLI::Range(0, 232));
  app.add_option("--participant-id", participant_id,
                 "DDS participant id (a node restarted by the launcher: not the killed one's)")
      ->check(CLI::Range(0, 31));
  app.add_option("--run-dir", run_dir, "Where the node's log, stats (and run.hlog) go, instead of the configuration's (hil node)");
  app.add_option("--progress-fd", progress_fd,
                 "An open pipe on which the node reports its simulated time every 50 ms (the launcher's, for the plant)")
      ->check(CLI::NonNegativeNumber);
  if (program.options) program.options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (participant_id >= 0) setenv("HIL_DDS_PARTICIPANT_ID", std::to_string(participant_id).c_str(), 1);  // dds::Participant
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  std::signal(SIGPIPE, SIG_IGN);  // a progress pipe whose reader has gone: the report is dropped, not the node
  try {
    config::RunConfig rc = config::load_run_config(config_path);
    if (domain >= 0) rc.domain_id = static_cast<std::uint32_t>(domain);
    if (!run_dir.empty()) rc.run_dir = run_dir;
    if (program.adjust) program.adjust(rc);
    const config::LoadedRun run = config::load_run(std::move(rc));
    return program.run({run, g_stop, std::cout, progress_fd});
  } catch (const std::exception& e) {
    std::cerr << program.name << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hil::nodes
