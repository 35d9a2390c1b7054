// A campaign's comparison with the analysis (docs/controller.md "Grading"): counted by hand
// over a made-up matrix, for ours and for a controller of the user's own.
#include <gtest/gtest.h>

#include "hil/postrun/campaign_table.hpp"

using namespace hil;
using core::LimitVerdict;

namespace {

launch::CampaignDrill drill(LimitVerdict ours, LimitVerdict failed_only, bool def6_ours, bool def6_failed_only) {
  launch::CampaignDrill d;
  d.airframe = "x";
  d.failed = {0};
  d.limit_verdict = ours;
  d.failed_only_limit_verdict = failed_only;
  d.predicted_hoverable = def6_ours;
  d.single_loss_hoverable = def6_failed_only;
  return d;
}

nlohmann::json report(const std::string& verdict) { return {{"verdict", verdict}, {"peak_position_error_m", 0.2}, {"recovery_time_s", nullptr}}; }

}  // namespace

TEST(CampaignComparison, CountsTheRecoveriesAmongTheLossesTheTheoryAllows) {
  const auto R = LimitVerdict::kRecoverable, N = LimitVerdict::kNotHoverable;
  // 1: allowed either way, recovered. 2: allowed either way, lost. 3: allowed only with the
  // failed rotor alone off, recovered. 4: allowed by neither, recovered anyway.
  const std::vector<launch::CampaignDrill> drills = {drill(R, R, true, true), drill(R, R, true, true), drill(N, R, false, true),
                                                     drill(N, N, false, false)};
  const std::vector<nlohmann::json> reports = {report("recovered"), report("lost"), report("recovered"), report("recovered")};
  const auto rows = postrun::campaign_rows(drills, reports);

  config::CampaignFile ours;
  ours.name = "m";
  const nlohmann::json a = postrun::campaign_json(ours, rows)["comparison"];
  EXPECT_EQ(a["allowed"], 2);  // drills 1, 2 (ours stops the opposite rotor: drill 3 is not allowed to it)
  EXPECT_EQ(a["recovered_where_allowed"], 1);
  EXPECT_EQ(a["recovered"], 3);
  EXPECT_EQ(a["def6_allowed"], 2);
  EXPECT_EQ(a["text"], "hil-controller recovered 1 of the 2 losses the theory allows (limit-aware prediction), and 2 it does not");

  config::CampaignFile theirs = ours;
  theirs.controller.command = "/opt/ctl";
  theirs.controller.version = "3";
  const nlohmann::json j = postrun::campaign_json(theirs, rows);
  const nlohmann::json b = j["comparison"];
  EXPECT_EQ(b["allowed"], 3);  // drills 1, 2, 3
  EXPECT_EQ(b["recovered_where_allowed"], 2);
  EXPECT_EQ(b["def6_allowed"], 3);
  EXPECT_EQ(b["recovered_where_def6_allowed"], 2);
  EXPECT_EQ(b["text"], "your controller (/opt/ctl) recovered 2 of the 3 losses the theory allows (limit-aware prediction), and 1 it does not");
  EXPECT_EQ(j["controller"]["built_in"], false);
  EXPECT_EQ(j["controller"]["version"], "3");
}

TEST(CampaignComparison, OneLossIsSingular) {
  EXPECT_EQ(postrun::comparison_text("/c", 1, 0, 0), "your controller (/c) recovered 0 of the 1 loss the theory allows (limit-aware prediction)");
}
