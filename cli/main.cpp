// hil: the testbed's command-line tool. Subcommands are thin: the work is in libraries.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "analyze_command.hpp"
#include "bench_command.hpp"
#include "campaign_command.hpp"
#include "drill_command.hpp"
#include "fly_command.hpp"
#include "log_command.hpp"
#include "node_command.hpp"
#include "replay_command.hpp"
#include "reproduce_command.hpp"
#include "runs_command.hpp"
#include "security_command.hpp"
#include "view_command.hpp"

namespace {

// Where the shipped data (airframes/, drills/) lives: $HIL_HOME, else the source tree it was built from.
std::string data_root() {
  if (const char* home = std::getenv("HIL_HOME"); home != nullptr && *home != '\0') return home;
  return HIL_SOURCE_DIR;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "hil: hardware-in-the-loop testbed for tilted multirotors.\n"
      "Analyze airframes (actuation, static hoverability, rotor-loss robustness), fly them in\n"
      "closed loop over DDS, run fault drills, inspect and replay run logs.",
      "hil"};
  app.set_version_flag("--version", std::string("hil ") + HIL_VERSION);
  app.require_subcommand(0, 1);

  hil::cli::AnalyzeOptions analyze;
  hil::cli::add_analyze_command(app, analyze);
  hil::cli::FlyOptions fly;
  hil::cli::add_fly_command(app, fly);
  hil::cli::DrillOptions drill;
  hil::cli::add_drill_command(app, drill);
  hil::cli::CampaignOptions campaign;
  hil::cli::add_campaign_command(app, campaign);
  hil::cli::BenchOptions bench;
  hil::cli::add_bench_command(app, bench);
  hil::cli::LogOptions log;
  hil::cli::add_log_command(app, log);
  hil::replay::ReplayOptions replay;
  hil::cli::SecureRun replay_secure;
  hil::cli::add_replay_command(app, replay, replay_secure);
  hil::cli::NodeOptions node;
  hil::cli::add_node_command(app, node);
  hil::cli::SecurityOptions security;
  hil::cli::add_security_command(app, security);
  hil::cli::ViewOptions view;
  hil::cli::add_view_command(app, view);
  hil::cli::RunsOptions runs;
  hil::cli::add_runs_command(app, runs);
  hil::cli::ReproduceOptions reproduce;
  hil::cli::add_reproduce_command(app, reproduce);

  fly.argv.assign(argv, argv + argc);
  bench.argv.assign(argv, argv + argc);
  drill.argv.assign(argv, argv + argc);
  replay.argv.assign(argv, argv + argc);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const std::string airframes = (std::filesystem::path(data_root()) / "airframes").string();
  if (app.got_subcommand("analyze")) return hil::cli::run_analyze(analyze, airframes);
  if (app.got_subcommand("fly")) return hil::cli::run_fly(fly, airframes);
  const std::string drills = (std::filesystem::path(data_root()) / "drills").string();
  if (app.got_subcommand("drill")) return hil::cli::run_drill(drill, airframes, drills);
  if (app.got_subcommand("reproduce")) return hil::cli::run_reproduce(reproduce, airframes, drills);
  if (app.got_subcommand("campaign")) return hil::cli::run_campaign(campaign, airframes, data_root());
  if (app.got_subcommand("log")) return hil::cli::run_log(log);
  if (app.got_subcommand("replay")) return hil::cli::run_replay(replay, replay_secure);
  if (app.got_subcommand("node")) return hil::cli::run_node_command(node);
  if (app.got_subcommand("security")) return hil::cli::run_security(app, security);
  if (app.got_subcommand("bench")) return hil::cli::run_bench(bench, airframes);
  if (app.got_subcommand("view")) return hil::cli::run_view(view);
  if (app.got_subcommand("runs")) return hil::cli::run_runs(runs, std::cin, ::isatty(0) == 1, std::cout, std::cerr);
  std::cout << app.help();
  return 0;
}
