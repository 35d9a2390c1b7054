#include "hil/analysis/analysis_json.hpp"

#include <cmath>
#include <numbers>

namespace hil::analysis {

namespace {

using core::AirframeAnalysis;
using core::LossCase;
using nlohmann::json;

std::vector<int> one_based(const std::vector<int>& zero_based) {
  std::vector<int> out;
  for (int k : zero_based) out.push_back(k + 1);
  return out;
}

json matrix_json(const Eigen::MatrixXd& M) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

json vec_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json margin_json(double m) { return std::isfinite(m) ? json(m) : json(nullptr); }

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json authority_json(const core::HoverAuthority& a) {
  if (!a.defined) return nullptr;
  json j;
  j["within_limits"] = a.within_limits;
  j["angular_acceleration_margin_radps2"] = number_or_null(a.angular_acceleration_margin_radps2);
  j["weakest_direction"] = a.weakest_direction_B.isZero() ? json(nullptr) : vec_json(a.weakest_direction_B);
  j["tilt_deg"] = a.tilt_rad * 180.0 / std::numbers::pi;
  j["tilt_axis_acceleration_radps2"] = a.tilt_axis_acceleration_radps2;
  const bool interval = a.thrust_min_N <= a.thrust_max_N;
  j["thrust_range_N"] = interval ? json::array({a.thrust_min_N, a.thrust_max_N}) : json(nullptr);
  return j;
}

json loss_json(const LossCase& lc, const core::Airframe& af) {
  json j;
  if (lc.lost.size() == 1) {
    j["rotor"] = lc.lost[0] + 1;
  } else {
    j["rotors"] = one_based(lc.lost);
  }
  j["statically_hoverable"] = lc.hover.statically_hoverable;
  j["hover_margin"] = margin_json(lc.hover.hover_margin);
  j["rank_F2"] = lc.actuation.rank_F2;
  j["coupling"] = core::to_string(lc.actuation.coupling);
  j["preferential_direction"] = lc.hover.d_star_B.isZero() ? json(nullptr) : vec_json(lc.hover.d_star_B);
  j["authority"] = authority_json(lc.authority);
  j["limit_verdict"] = core::to_string(core::limit_verdict(lc.hover, lc.authority, af.mass_kg, af.gravity_mps2, kHoverHeightM));
  return j;
}

}  // namespace

json analysis_json(const config::AirframeFile& file, const AirframeAnalysis& r, bool pairs) {
  const core::Airframe& af = file.airframe;
  const int n = af.n_rotors();
  json j;
  j["airframe"] = af.name;
  j["source"] = file.source;
  j["n_rotors"] = n;
  j["failed_rotors"] = one_based(r.failed);
  j["healthy_rotors"] = one_based(r.active);
  j["mass_kg"] = af.mass_kg;
  j["weight_N"] = af.weight_N();
  j["rank_F1"] = r.actuation.rank_F1;
  j["rank_F2"] = r.actuation.rank_F2;
  j["rank_F"] = r.actuation.rank_F;
  j["coupling"] = core::to_string(r.actuation.coupling);
  j["free_force_dim"] = r.actuation.free_force_dim;
  j["force_dim"] = r.actuation.force_dim;
  j["decoupled"] = {
      {"D1", r.actuation.D1}, {"D2", r.actuation.D2}, {"D3", r.actuation.D3}, {"SD1", r.actuation.SD1}, {"SD2", r.actuation.SD2}};
  j["conditions"] = {{"rank_F2_full", r.hover.rank_F2_full},
                     {"positive_kernel", r.hover.positive_kernel},
                     {"force_in_kernel", r.hover.force_in_kernel}};
  j["statically_hoverable"] = r.hover.statically_hoverable;
  j["hover_margin"] = margin_json(r.hover.hover_margin);
  j["preferential_direction"] = r.hover.d_star_B.isZero() ? json(nullptr) : vec_json(r.hover.d_star_B);
  // u_bar (sum 1 over the healthy rotors, failed ones 0): d* = F1 u_bar / |F1 u_bar|.
  j["u_bar"] = r.hover.u_bar.size() == static_cast<Eigen::Index>(r.active.size()) && !r.active.empty()
                   ? vec_json(core::expand_to_all(r.hover.u_bar, r.active, n))
                   : json(nullptr);
  if (r.hover_input.defined) {
    j["hover_speeds_radps"] = vec_json(core::expand_to_all(r.hover_input.speed_radps, r.active, n));
    j["hover_percent_of_max"] = vec_json(core::expand_to_all(r.hover_input.percent_of_max, r.active, n));
    j["hover_within_limits"] = r.hover_input.within_limits;
  } else {
    j["hover_speeds_radps"] = nullptr;
    j["hover_percent_of_max"] = nullptr;
    j["hover_within_limits"] = false;
  }
  j["authority"] = authority_json(r.authority);
  j["limit_verdict"] = core::to_string(core::limit_verdict(r.hover, r.authority, af.mass_kg, af.gravity_mps2, kHoverHeightM));
  json losses = json::array();
  for (const auto& lc : r.single_losses) losses.push_back(loss_json(lc, af));
  j["rotor_loss"] = losses;
  j["robustness"] = core::to_string(r.robustness);
  if (pairs) {
    json p = json::array();
    for (const auto& lc : r.pair_losses) p.push_back(loss_json(lc, af));
    j["pair_loss"] = p;
  }
  j["F1"] = matrix_json(r.allocation.F1);
  j["F2"] = matrix_json(r.allocation.F2);
  return j;
}

}  // namespace hil::analysis
