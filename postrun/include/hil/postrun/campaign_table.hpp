// A campaign's result: each drill's verdict against the analysis' two predictions for the
// rotors left (seed 000 Def. 6, and the limit-aware one), as campaign.json and campaign.csv.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/config/campaign_file.hpp"
#include "hil/launch/campaign.hpp"

namespace hil::postrun {

struct CampaignRow {
  const launch::CampaignDrill* drill = nullptr;
  std::vector<int> off;          // rotors off, 0-based
  std::string verdict = "none";  // the drill's, "none" without a report
  bool agrees = false;           // Def. 6 predicted hover exactly when it recovered
  bool agrees_limit_aware = false;
  double peak_position_error_m = -1.0;  // -1 without a report
  nlohmann::json json;                  // the row of campaign.json
  std::string csv;                      // the line of campaign.csv
};

// `reports[i]`: drill i's report.json content (empty when it wrote none).
std::vector<CampaignRow> campaign_rows(const std::vector<launch::CampaignDrill>& drills,
                                       const std::vector<nlohmann::json>& reports);

extern const char* const kCampaignCsvHeader;

// "your controller (CMD) recovered 4 of the 6 losses the theory allows (limit-aware
// prediction)": of the drills the limit-aware analysis predicts recoverable, how many the
// controller recovered (and how many it recovered beyond them).
std::string comparison_text(const std::string& controller, int allowed, int recovered_allowed, int recovered);

// campaign.json's content. Its `disagreements` (and the exit status) count the limit-aware
// prediction (it implies Def. 6); Def. 6 alone is counted beside it; `comparison` says how
// many of the losses the theory allows the controller recovered.
nlohmann::json campaign_json(const config::CampaignFile& c, const std::vector<CampaignRow>& rows);

}  // namespace hil::postrun
