#include "hil/postrun/campaign_table.hpp"

#include <sstream>

namespace hil::postrun {

namespace {

std::string rotors_text(const std::vector<int>& r) {
  std::string s;
  for (int i : r) s += (s.empty() ? "" : " ") + std::to_string(i + 1);
  return s;
}

CampaignRow campaign_row(const launch::CampaignDrill& d, const nlohmann::json& report) {
  CampaignRow row;
  row.drill = &d;
  for (int i = 0; i < 16; ++i) {
    if ((d.disabled >> i) & 1u) row.off.push_back(i);
  }
  const bool have_report = !report.empty();
  row.verdict = have_report ? report.value("verdict", "none") : "none";
  row.agrees = d.predicted_hoverable == (row.verdict == "recovered");
  row.agrees_limit_aware = (d.limit_verdict == core::LimitVerdict::kRecoverable) == (row.verdict == "recovered");
  row.peak_position_error_m = have_report ? report.value("peak_position_error_m", -1.0) : -1.0;
  nlohmann::json& j = row.json;
  j = {{"airframe", d.airframe},
       {"failed_rotors", nlohmann::json::array()},
       {"seed", d.seed},
       {"rotors_off", nlohmann::json::array()},
       {"verdict", row.verdict},
       {"predicted_hoverable", d.predicted_hoverable},
       {"table_ii_hoverable", d.single_loss_hoverable},
       {"agrees", row.agrees},
       {"limit_aware_prediction", core::to_string(d.limit_verdict)},
       {"agrees_limit_aware", row.agrees_limit_aware},
       {"run_dir", d.run_dir}};
  for (int i : d.failed) j["failed_rotors"].push_back(i + 1);
  for (int i : row.off) j["rotors_off"].push_back(i + 1);
  j["peak_position_error_m"] = have_report ? report["peak_position_error_m"] : nlohmann::json(nullptr);
  j["recovery_time_s"] = have_report ? report["recovery_time_s"] : nlohmann::json(nullptr);
  std::ostringstream csv;
  csv << d.airframe << "," << rotors_text(d.failed) << "," << d.seed << "," << rotors_text(row.off) << "," << row.verdict << ","
      << d.predicted_hoverable << "," << d.single_loss_hoverable << "," << row.agrees << "," << core::to_string(d.limit_verdict)
      << "," << row.agrees_limit_aware << "," << row.peak_position_error_m << ","
      << (j["recovery_time_s"].is_number() ? std::to_string(j["recovery_time_s"].get<double>()) : "") << "\n";
  row.csv = csv.str();
  return row;
}

}  // namespace

std::string comparison_text(const std::string& controller, int allowed, int recovered_allowed, int recovered) {
  std::string t = (controller == "hil-controller" ? "hil-controller" : "your controller (" + controller + ")") + " recovered " +
                  std::to_string(recovered_allowed) + " of the " + std::to_string(allowed) + " loss" + (allowed == 1 ? "" : "es") +
                  " the theory allows (limit-aware prediction)";
  if (recovered > recovered_allowed)
    t += ", and " + std::to_string(recovered - recovered_allowed) + " it does not";
  return t;
}

const char* const kCampaignCsvHeader =
    "airframe,failed_rotors,seed,rotors_off,verdict,predicted_hoverable,table_ii_hoverable,agrees,limit_aware_prediction,"
    "agrees_limit_aware,peak_position_error_m,recovery_time_s\n";

std::vector<CampaignRow> campaign_rows(const std::vector<launch::CampaignDrill>& drills,
                                       const std::vector<nlohmann::json>& reports) {
  std::vector<CampaignRow> rows;
  for (std::size_t i = 0; i < drills.size(); ++i) rows.push_back(campaign_row(drills[i], reports[i]));
  return rows;
}

nlohmann::json campaign_json(const config::CampaignFile& c, const std::vector<CampaignRow>& rows) {
  int disagreements = 0, def6_disagreements = 0;
  int allowed = 0, recovered_allowed = 0, def6_allowed = 0, recovered_def6_allowed = 0, recovered = 0;
  nlohmann::json json_rows = nlohmann::json::array();
  for (const CampaignRow& row : rows) {
    def6_disagreements += row.agrees ? 0 : 1;
    disagreements += row.agrees_limit_aware ? 0 : 1;
    const bool ok = row.verdict == "recovered";
    const bool limit_allows = row.drill->limit_verdict == core::LimitVerdict::kRecoverable;
    recovered += ok;
    allowed += limit_allows;
    recovered_allowed += limit_allows && ok;
    def6_allowed += row.drill->predicted_hoverable;
    recovered_def6_allowed += row.drill->predicted_hoverable && ok;
    json_rows.push_back(row.json);
  }
  const std::string controller = c.controller.given() ? c.controller.command : "hil-controller";
  const nlohmann::json comparison = {{"allowed", allowed},
                                     {"recovered_where_allowed", recovered_allowed},
                                     {"def6_allowed", def6_allowed},
                                     {"recovered_where_def6_allowed", recovered_def6_allowed},
                                     {"recovered", recovered},
                                     {"text", comparison_text(controller, allowed, recovered_allowed, recovered)}};
  return {{"campaign", c.name},
          {"source", c.source},
          {"controller", {{"command", controller},
                          {"version", c.controller.version.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.controller.version)},
                          {"built_in", !c.controller.given()}}},
          {"drills", json_rows.size()},
          {"disagreements", disagreements},
          {"def6_disagreements", def6_disagreements},
          {"comparison", comparison},
          {"rows", json_rows}};
}

}  // namespace hil::postrun
