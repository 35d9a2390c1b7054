// `hil campaign FILE`: a matrix of drills (airframes x failed rotors x seeds) run in parallel,
// each with its own DDS domain (and in HIL its own sandbox and bus); one table compares each
// drill's verdict with the prediction of the analysis (seed 000 Def. 6 / Table II).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "controller_option.hpp"
#include "security_command.hpp"

namespace hil::cli {

struct CampaignOptions {
  std::string file;
  bool list = false;                   // --list: print one `hil drill` command per drill, run none
  std::vector<std::string> merge_dirs;  // `campaign merge DIR...`: the table from drills run elsewhere
  std::string run_dir;
  std::string runs_root = "runs";
  int parallel = 0;       // 0: the file's
  std::string json_path;  // --json FILE: the speed figures as one JSON object
  SecureRun secure;       // --secure: every drill with it
  ControllerOption controller;  // --controller: every drill with it, over the file's
  // --keep-logs: "disagreeing" (default) keeps the run log of a drill that disagrees with a
  // prediction or was lost, and only the reports of the others; "all" keeps every log.
  std::string keep_logs = "disagreeing";
  bool in_process = false;  // --in-process: every drill `hil drill --in-process`
  // --family F --sweep NAME=A:B:S [--base B]: the airframes are the members of a generator
  // sweep (a robustness atlas), not the file's.
  std::string family, sweep, base;
};

void add_campaign_command(CLI::App& app, CampaignOptions& opts);
// data_root: where airframes/ and drills/ live (HIL_HOME), for --list's commands.
int run_campaign(const CampaignOptions& opts, const std::string& airframes_dir, const std::string& data_root);

}  // namespace hil::cli
