// `hil campaign FILE`: a matrix of drills (airframes x failed rotors x seeds) run in parallel,
// each with its own DDS domain (and in HIL its own sandbox and bus); one table compares each
// drill's verdict with the prediction of the analysis (seed 000 Def. 6 / Table II).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hil::cli {

struct CampaignOptions {
  std::string file;
  std::string run_dir;
  std::string runs_root = "runs";
  int parallel = 0;       // 0: the file's
  std::string json_path;  // --json FILE: the speed figures as one JSON object
};

void add_campaign_command(CLI::App& app, CampaignOptions& opts);
int run_campaign(const CampaignOptions& opts, const std::string& airframes_dir);

}  // namespace hil::cli
