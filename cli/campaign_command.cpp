#include "campaign_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "hil/config/campaign_file.hpp"
#include "hil/launch/campaign.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/postrun/campaign_table.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;

int error(const std::string& msg) {
  std::cerr << "hil campaign: error: " << msg << "\n";
  return 2;
}

std::string rotors_text(const std::vector<int>& r) {
  std::string s;
  for (int i : r) s += (s.empty() ? "" : ",") + std::to_string(i + 1);
  return s;
}

// The table on stdout, campaign.csv and campaign.json; the exit status.
int report_campaign(const CampaignOptions& o, const config::CampaignFile& c, const std::string& dir,
                    const std::vector<launch::CampaignDrill>& drills, const std::vector<nlohmann::json>& reports, int parallel,
                    double wall_s) {
  const std::vector<postrun::CampaignRow> rows = postrun::campaign_rows(drills, reports);
  std::ofstream csv(dir + "/campaign.csv");
  csv << postrun::kCampaignCsvHeader;
  std::printf("%-12s %-8s %-5s %-9s %-10s %-14s %-7s %-21s %-7s %s\n", "airframe", "failed", "seed", "off", "verdict", "Def. 6",
              "agrees", "limit-aware", "agrees", "peak e_p");
  for (const postrun::CampaignRow& row : rows) {
    const launch::CampaignDrill& d = *row.drill;
    csv << row.csv;
    std::printf("%-12s %-8s %-5llu %-9s %-10s %-14s %-7s %-21s %-7s %.3f m\n", d.airframe.c_str(), rotors_text(d.failed).c_str(),
                static_cast<unsigned long long>(d.seed), rotors_text(row.off).c_str(), row.verdict.c_str(),
                d.predicted_hoverable ? "hoverable" : "not hoverable", row.agrees ? "yes" : "NO",
                core::to_string(d.limit_verdict), row.agrees_limit_aware ? "yes" : "NO", row.peak_position_error_m);
  }
  nlohmann::json out = postrun::campaign_json(c, rows);
  const double per_hour = wall_s > 0 ? 3600.0 * static_cast<double>(drills.size()) / wall_s : 0.0;
  const nlohmann::json speed = {{"drills", drills.size()},
                                {"parallel", parallel},
                                {"wall_s", wall_s},
                                {"sim_s", c.duration_s * static_cast<double>(drills.size())},
                                {"drills_per_hour", per_hour}};
  out["speed"] = speed;
  std::ofstream(dir + "/campaign.json") << out.dump(2) << "\n";
  if (!o.json_path.empty() && !(std::ofstream(o.json_path) << speed.dump(2) << "\n")) {
    std::cerr << "hil campaign: error: cannot write " << o.json_path << "\n";
  }
  const int disagreements = out["disagreements"].get<int>();
  std::printf("%zu drills, %d disagree with the limit-aware prediction, %d with Def. 6 alone%s\n", drills.size(), disagreements,
              out["def6_disagreements"].get<int>(),
              disagreements ? " (listed above with agrees = NO; see each run's report.html)" : "");
  std::printf("%.0f s of wall time, %d at a time: %.0f drills per hour\n", wall_s, parallel, per_hour);
  std::cout << dir << "\n";
  return disagreements == 0 ? 0 : 1;
}

}  // namespace

void add_campaign_command(CLI::App& app, CampaignOptions& o) {
  CLI::App* cmd =
      app.add_subcommand("campaign",
                         "Run a matrix of fault drills (airframes x failed rotors, single and pairs, x seeds) in parallel\n"
                         "and compare each verdict with the analysis' two predictions for the rotors left: seed 000 Def. 6,\n"
                         "and the limit-aware one (hover within the speed limits, authority for the transient). Writes "
                         "campaign.json and campaign.csv; prints the run directory last.");
  cmd->add_option("file", o.file, "Campaign YAML (docs/drills.md), e.g. campaigns/hexarotors-single.yaml")->required();
  cmd->add_option("--run-dir", o.run_dir, "Campaign directory (default runs/<time>-campaign-<name>)");
  cmd->add_option("--parallel", o.parallel, "Drills at once (default: the file's)")->check(CLI::Range(1, 64));
  cmd->add_option("--json", o.json_path, "Also write the speed figures (wall_s, drills_per_hour, ...) as one JSON object here");
}

int run_campaign(const CampaignOptions& o, const std::string& airframes_dir) {
  config::CampaignFile c;
  try {
    c = config::load_campaign_file(o.file, airframes_dir);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  }
  std::string dir;
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, "campaign-" + c.name, dir); !e.empty()) return error(e);
  std::vector<launch::CampaignDrill> drills;
  if (const std::string e = launch::plan_campaign(c, dir, drills); !e.empty()) return error(e);

  const int parallel = o.parallel > 0 ? o.parallel : c.parallel;
  std::cerr << "hil campaign: " << c.name << ": " << drills.size() << " drills, " << parallel << " at a time, "
            << config::to_string(c.wiring) << ", " << c.duration_s << " s each\n";
  std::vector<nlohmann::json> reports(drills.size());
  std::size_t done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string failed = launch::run_campaign_drills(drills, parallel, dir, [&](std::size_t i, const launch::Child& child) {
    const launch::CampaignDrill& d = drills[i];
    reports[i] = postrun::read_json_file(d.run_dir + "/report.json");
    ++done;
    const std::string verdict = !reports[i].empty() ? reports[i].value("verdict", "?") : "no report (" + child.describe() + ")";
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "  [%zu/%zu] %-26s %-10s predicted %-13s limit-aware %-20s %6.0f s\n", done, drills.size(),
                 d.name.c_str(), verdict.c_str(), d.predicted_hoverable ? "hoverable" : "not hoverable",
                 core::to_string(d.limit_verdict), wall);
  });
  if (!failed.empty()) return error(failed);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report_campaign(o, c, dir, drills, reports, parallel, wall_s);
}

}  // namespace hil::cli
