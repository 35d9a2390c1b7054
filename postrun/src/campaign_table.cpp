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

namespace {

// Whether the analysis allows recovering the drill's loss, limit-aware and by Def. 6 alone.
// Ours is judged on the rotors it will have left (its stop-opposite policy); another
// controller may stop the opposite rotor or not, so either set of rotors left counts.
struct Allowed {
  bool limit_aware = false, def6 = false;
};
Allowed theory_allows(const launch::CampaignDrill& d, bool built_in) {
  const auto ok = [](core::LimitVerdict v) { return v == core::LimitVerdict::kRecoverable; };
  if (built_in) return {ok(d.limit_verdict), d.predicted_hoverable};
  return {ok(d.limit_verdict) || ok(d.failed_only_limit_verdict), d.predicted_hoverable || d.single_loss_hoverable};
}

// campaign.json's `comparison`: of the losses the theory allows, how many the controller recovered.
nlohmann::json comparison_json(const std::string& controller, bool built_in, const std::vector<CampaignRow>& rows) {
  int allowed = 0, recovered_allowed = 0, def6_allowed = 0, recovered_def6_allowed = 0, recovered = 0;
  for (const CampaignRow& row : rows) {
    const bool ok = row.verdict == "recovered";
    const Allowed a = theory_allows(*row.drill, built_in);
    recovered += ok;
    allowed += a.limit_aware;
    recovered_allowed += a.limit_aware && ok;
    def6_allowed += a.def6;
    recovered_def6_allowed += a.def6 && ok;
  }
  return {{"allowed", allowed},
          {"recovered_where_allowed", recovered_allowed},
          {"def6_allowed", def6_allowed},
          {"recovered_where_def6_allowed", recovered_def6_allowed},
          {"recovered", recovered},
          {"rotors_left", built_in ? "the controller's stop-opposite policy" : "the failed rotors removed, or also the opposite ones"},
          {"text", comparison_text(controller, allowed, recovered_allowed, recovered)}};
}

}  // namespace

nlohmann::json campaign_json(const config::CampaignFile& c, const std::vector<CampaignRow>& rows) {
  int disagreements = 0, def6_disagreements = 0;
  nlohmann::json json_rows = nlohmann::json::array();
  for (const CampaignRow& row : rows) {
    def6_disagreements += row.agrees ? 0 : 1;
    disagreements += row.agrees_limit_aware ? 0 : 1;
    json_rows.push_back(row.json);
  }
  const bool built_in = !c.controller.given();
  const std::string controller = built_in ? "hil-controller" : c.controller.command;
  return {{"campaign", c.name},
          {"source", c.source},
          {"controller", {{"command", controller},
                          {"version", c.controller.version.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.controller.version)},
                          {"built_in", built_in}}},
          {"drills", json_rows.size()},
          {"disagreements", disagreements},
          {"def6_disagreements", def6_disagreements},
          {"comparison", comparison_json(controller, built_in, rows)},
          {"rows", json_rows}};
}

}  // namespace hil::postrun
