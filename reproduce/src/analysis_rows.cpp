// The fast rows: seed 000 Props. 5-8, Table II, eqs. 40-44; thesis eq. 7.3; seed 003 eq. 6.
// Each compares our analysis (hil_core on the shipped airframe files, as `hil analyze` does)
// with the paper's closed form or statement, typed in here from the paper text.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <variant>

#include "hil/config/airframe_file.hpp"
#include "hil/core/allocation.hpp"
#include "hil/core/analysis.hpp"
#include "hil/core/geometry.hpp"
#include "rows_internal.hpp"

namespace hil::reproduce {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

config::AirframeFile shipped(const Context& c, const std::string& name) {
  return config::load_airframe_file(c.airframes_dir + "/" + name + ".yaml");
}

const core::HexarotorGeometry& hex_geometry(const config::AirframeFile& af) {
  return std::get<core::HexarotorGeometry>(af.generator.value().geometry);
}

double det_gram(const Eigen::MatrixXd& G) { return (G * G.transpose()).determinant(); }

struct PropSpec {
  const char* id;
  const char* prop;
  const char* airframe;
  core::Robustness paper;
  const char* quote;
};

Row prop_row(const Context& c, const PropSpec& s) {
  const config::AirframeFile af = shipped(c, s.airframe);
  const core::AirframeAnalysis an = core::analyze_airframe(af.airframe, {}, false);
  Row r;
  r.id = s.id;
  r.seed = "000";
  r.title = std::string(s.prop) + ": rotor-loss robustness of " + s.airframe;
  r.source = std::string("seed 000 Sec. V, ") + s.prop + " (Defs. 8-9)";
  r.paper_value = std::string(core::to_string(s.paper)) + ": \"" + s.quote + "\"";
  std::string per_rotor;
  nlohmann::json hoverable = nlohmann::json::array();
  for (const core::LossCase& lc : an.single_losses) {
    hoverable.push_back(lc.hover.statically_hoverable);
    per_rotor += lc.hover.statically_hoverable ? "y" : "n";
  }
  r.our_value = std::string(core::to_string(an.robustness)) + " (static hover after losing rotor 1..6: " + per_rotor + ")";
  r.command = std::string("hil analyze ") + s.airframe;
  r.tolerance = "exact (Def. 9 verdict; Def. 6 by linear programs)";
  r.agrees = an.robustness == s.paper;
  r.reason = r.agrees ? "" : "our Def. 6 analysis finds a different set of hoverable single losses: " + per_rotor;
  r.data = {{"airframe", s.airframe},
            {"paper", core::to_string(s.paper)},
            {"ours", core::to_string(an.robustness)},
            {"single_loss_hoverable", hoverable}};
  return r;
}

// Table II: a parameter is "influential" for a property when some non-zero value of it (the
// others 0) gives a different verdict than the (0,0,0)-hexarotor.
struct TableTwo {
  bool full_actuation[3] = {false, false, false};  // alpha, beta, gamma
  bool robustness[3] = {false, false, false};
};

TableTwo table_two(const config::AirframeFile& star) {
  TableTwo t;
  const auto verdicts = [&](double a, double b, double g) {
    core::HexarotorGeometry geo = hex_geometry(star);
    geo.alpha_rad = a, geo.beta_rad = b, geo.gamma_rad = g, geo.coaxial_offset_m = 0.0;
    core::Airframe af = star.airframe;
    af.rotors = core::make_hexarotor(geo, star.generator->propulsion);
    const core::AirframeAnalysis an = core::analyze_airframe(af, {}, false);
    return std::pair{an.actuation.rank_F == 6, an.robustness == core::Robustness::kFullyRobust};
  };
  const auto base = verdicts(0, 0, 0);
  for (int p = 0; p < 3; ++p)
    for (double deg : {5.0, 15.0, 25.0, 35.0, 45.0, 60.0}) {  // gamma in (0, pi/3] as eq. 31
      double ang[3] = {0, 0, 0};
      ang[p] = deg * kDeg;
      const auto v = verdicts(ang[0], ang[1], ang[2]);
      t.full_actuation[p] = t.full_actuation[p] || v.first != base.first;
      t.robustness[p] = t.robustness[p] || v.second != base.second;
    }
  return t;
}

Row table_two_row(const Context& c) {
  const TableTwo t = table_two(shipped(c, "star-hex"));
  // Table II as printed: full-actuation influential / influential / uninfluential;
  // failure full robustness uninfluential / influential / influential.
  const bool paper_fa[3] = {true, true, false}, paper_rb[3] = {false, true, true};
  const char* names[3] = {"alpha", "beta", "gamma"};
  const auto word = [](bool b) { return b ? "influential" : "uninfluential"; };
  Row r;
  r.id = "000-table2";
  r.seed = "000";
  r.title = "Table II: the role of alpha, beta, gamma for full actuation and full robustness";
  r.source = "seed 000 Sec. V-A, Table II";
  r.paper_value = "full actuation: alpha influential, beta influential, gamma uninfluential; failure full robustness: alpha "
                  "uninfluential, beta influential, gamma influential";
  r.command = "hil analyze --family hexarotor --sweep alpha=5:60:5 --beta 0 --gamma 0 (and beta, gamma alike)";
  r.tolerance = "exact (each angle swept over 5..60 deg, the others 0)";
  r.agrees = true;
  nlohmann::json cells = nlohmann::json::array();
  std::string fa, rb;
  for (int p = 0; p < 3; ++p) {
    r.agrees = r.agrees && t.full_actuation[p] == paper_fa[p] && t.robustness[p] == paper_rb[p];
    fa += std::string(p ? ", " : "") + names[p] + " " + word(t.full_actuation[p]);
    rb += std::string(p ? ", " : "") + names[p] + " " + word(t.robustness[p]);
    cells.push_back({{"angle", names[p]},
                     {"full_actuation", {{"paper", word(paper_fa[p])}, {"ours", word(t.full_actuation[p])}}},
                     {"full_robustness", {{"paper", word(paper_rb[p])}, {"ours", word(t.robustness[p])}}}});
  }
  r.our_value = "full actuation (rank F = 6): " + fa + "; full robustness (Def. 9): " + rb;
  r.reason = r.agrees ? "" : "our sweep finds another role for at least one angle (see data)";
  r.data = {{"cells", cells}};
  return r;
}

// Table II's prediction for each shipped hexarotor, and the two-rotor losses.
Row table_two_airframes_row(const Context& c) {
  Row r;
  r.id = "000-table2-airframes";
  r.seed = "000";
  r.title = "Table II applied to every shipped hexarotor: one and two rotor losses";
  r.source = "seed 000 Table II, Props. 5-8, Sec. VI-A (Tilt-Hex), Sec. VIII (two losses: open question)";
  r.paper_value = "fully robust iff beta != 0 or gamma != 0 (alpha uninfluential); two losses: \"a fully 2-losses robust "
                  "hexarotor ... if such platform exists or not is still an open question\"";
  r.command = "hil analyze NAME --pairs";
  r.tolerance = "exact (Def. 9 verdict for one loss; none fully robust to two)";
  r.agrees = true;
  nlohmann::json rows = nlohmann::json::array();
  for (const char* name : {"star-hex", "alpha-hex", "beta-hex", "y-hex", "tilt-hex"}) {
    const config::AirframeFile af = shipped(c, name);
    const core::HexarotorGeometry& g = hex_geometry(af);
    const bool predicted = g.beta_rad != 0.0 || g.gamma_rad != 0.0;
    const core::AirframeAnalysis an = core::analyze_airframe(af.airframe, {}, true);
    const bool robust = an.robustness == core::Robustness::kFullyRobust;
    int pairs_ok = 0;
    for (const core::LossCase& lc : an.pair_losses) pairs_ok += lc.hover.statically_hoverable ? 1 : 0;
    const int pairs = static_cast<int>(an.pair_losses.size());
    r.agrees = r.agrees && robust == predicted && pairs_ok < pairs;
    r.our_value += std::string(r.our_value.empty() ? "" : "; ") + name + ": " + core::to_string(an.robustness) + ", " +
                   std::to_string(pairs_ok) + "/" + std::to_string(pairs) + " pairs hoverable";
    rows.push_back({{"airframe", name},
                    {"predicted_fully_robust", predicted},
                    {"ours", core::to_string(an.robustness)},
                    {"pairs_hoverable", pairs_ok},
                    {"pairs", pairs}});
  }
  r.reason = r.agrees ? "" : "an airframe's single-loss verdict differs from Table II's prediction, or one is fully 2-loss robust";
  r.data = {{"airframes", rows}};
  return r;
}

// Eqs. 40-41 (alpha-hex), 43-44 (beta-hex), Prop. 8 (y-hex): det(G2 G2^T), healthy and
// with each rotor lost. Read with c_tau^6 for the printed c_tau^2 (every entry of G2 is c_tau
// times a bracket), (43)'s "c^2 r^2 beta" as c_tau^6 c^2(beta) (at beta = 0 it must give
// Prop. 8's 54 c_tau^6 r^4), removing a column halves the determinant (41, 44).
Row determinants_row(const Context& c) {
  Row r;
  r.id = "000-eq40-44";
  r.seed = "000";
  r.title = "det(G2 G2^T) of the alpha-, beta- and gamma-hexarotors, healthy and with one rotor lost";
  r.source = "seed 000 Sec. V, eqs. (40), (41), (43), (44) and Prop. 8's proof";
  r.paper_value = "(40) 54 c_tau^2 (s a + r c a)^4 (c a - r s a)^2, (41) 27 c_tau^2 (...), (43) 54 c^2 r^2 b (1 + (r^2 - 1) c^2 b)^2, "
                  "(44) 27 (...), Prop. 8: 54 c^2 r^4";
  r.command = "hil analyze alpha-hex|beta-hex|y-hex --json (F2), det(F2 F2^T) against the closed forms";
  r.tolerance = "relative 1e-9";
  double worst = 0.0;
  nlohmann::json cases = nlohmann::json::array();
  for (const char* name : {"alpha-hex", "beta-hex", "y-hex"}) {
    const config::AirframeFile af = shipped(c, name);
    const core::HexarotorGeometry& g = hex_geometry(af);
    const double ct = af.generator->propulsion.c_tau_Nms2, ct6 = std::pow(ct, 6);
    const double rr = af.generator->propulsion.c_f_Ns2 * g.arm_length_m / ct;  // r = c_f l / c_tau
    double healthy = 0.0;
    if (std::string(name) == "alpha-hex") {
      const double A = std::sin(g.alpha_rad) + rr * std::cos(g.alpha_rad), B = std::cos(g.alpha_rad) - rr * std::sin(g.alpha_rad);
      healthy = 54 * ct6 * std::pow(A, 4) * B * B;  // (40)
    } else if (std::string(name) == "beta-hex") {
      const double c2 = std::pow(std::cos(g.beta_rad), 2), q = 1 + (rr * rr - 1) * c2;
      healthy = 54 * ct6 * c2 * q * q;  // (43)
    } else {
      healthy = 54 * ct6 * std::pow(rr, 4);  // Prop. 8
    }
    const core::Allocation a = core::allocation(af.airframe.rotors);
    double rel = std::abs(det_gram(a.F2) - healthy) / healthy;
    const bool closed_loss = std::string(name) != "y-hex";  // Prop. 8: "a complex non-linear function"
    for (int k = 0; k < 6 && closed_loss; ++k)
      rel = std::max(rel, std::abs(det_gram(core::without_rotors(a, {k}).F2) - healthy / 2) / (healthy / 2));
    worst = std::max(worst, rel);
    cases.push_back({{"airframe", name}, {"closed_form_healthy", healthy}, {"max_relative_difference", rel}});
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s: det %.4e, max rel. diff %.1e", r.our_value.empty() ? "" : "; ", name, det_gram(a.F2), rel);
    r.our_value += buf;
  }
  r.agrees = worst <= 1e-9;
  r.reason = "agreement with the printed formulas read as c_tau^6 (the printed c_tau^2 cannot be: every entry of G2 carries c_tau, "
             "so a 3x3 determinant of G2 G2^T carries c_tau^6) and (43)'s \"c^2 r^2 beta\" as c_tau^6 cos^2(beta); "
             "(41), (44): one column removed halves the determinant.";
  if (!r.agrees) r.reason = "a determinant differs from the corrected closed form by more than 1e-9 (see data); " + r.reason;
  r.data = {{"cases", cases}, {"max_relative_difference", worst}};
  return r;
}

// Thesis eq. 7.3: F of the tilted quadrotor, printed to 4 decimals.
Row thesis_f_row(const Context& c) {
  Eigen::Matrix<double, 6, 4> F73;
  F73 << 0.0042, -0.0052, -0.0042, 0.0052, -0.0052, -0.0042, 0.0052, 0.0042, 0.0074, 0.0074, 0.0074, 0.0074, -0.0008, 0.0029,
      0.0008, -0.0029, -0.0029, -0.0008, 0.0029, 0.0008, -0.0042, 0.0042, -0.0042, 0.0042;
  const config::AirframeFile af = shipped(c, "tilted-quad");
  const Eigen::MatrixXd F = core::allocation(af.airframe.rotors).F();
  const double diff = (F - F73).cwiseAbs().maxCoeff();
  Row r;
  r.id = "001-eq7.3";
  r.seed = "001";
  r.title = "F of the tilted quadrotor (alpha 35 deg, beta 25 deg, Table 7.1)";
  r.source = "thesis Sec. 7.1, eq. (7.3)";
  r.paper_value = "F = [0.0042 -0.0052 -0.0042 0.0052; -0.0052 -0.0042 0.0052 0.0042; 0.0074 x4; -0.0008 0.0029 0.0008 -0.0029; "
                  "-0.0029 -0.0008 0.0029 0.0008; -0.0042 0.0042 -0.0042 0.0042]";
  char buf[96];
  std::snprintf(buf, sizeof buf, "max |F - F(7.3)| = %.2e over the 24 entries", diff);
  r.our_value = buf;
  r.command = "hil analyze tilted-quad --json (F1, F2)";
  r.tolerance = "0.5e-4 per entry (the paper's 4 decimals)";
  r.agrees = diff <= 0.5e-4 + 1e-12;
  r.reason = r.agrees ? "" : "an entry differs by more than the rounding of the printed 4 decimals";
  r.data = {{"max_abs_difference", diff}, {"tolerance", 0.5e-4}};
  return r;
}

}  // namespace

std::vector<RowDef> fast_rows() {
  const auto prop = [](PropSpec s) { return [s](const Context& c) { return prop_row(c, s); }; };
  return {
      {"000-prop5", RowKind::kFast, "Prop. 5: star hexarotor fully vulnerable",
       prop({"000-prop5", "Prop. 5", "star-hex", core::Robustness::kFullyVulnerable,
             "Assume that alpha = beta = gamma = 0, then the resulting (0,0,0)-hexarotor GTM is fully vulnerable."})},
      {"000-prop6", RowKind::kFast, "Prop. 6: alpha-hexarotor fully vulnerable",
       prop({"000-prop6", "Prop. 6", "alpha-hex", core::Robustness::kFullyVulnerable,
             "Assume that beta = gamma = 0, then for any alpha in (-pi/2, pi/2] the resulting (alpha,0,0)-hexarotor GTM is fully "
             "vulnerable."})},
      {"000-prop7", RowKind::kFast, "Prop. 7: beta-hexarotor fully robust",
       prop({"000-prop7", "Prop. 7", "beta-hex", core::Robustness::kFullyRobust,
             "Assume that alpha = gamma = 0, then for any beta in (-pi/2, pi/2) such that |tan beta| != sqrt3 r ... the resulting "
             "(0,beta,0)-hexarotor GTM is fully robust."})},
      {"000-prop8", RowKind::kFast, "Prop. 8: Y-hexarotor fully robust",
       prop({"000-prop8", "Prop. 8", "y-hex", core::Robustness::kFullyRobust,
             "Assume that alpha = beta = 0, then for any gamma in (0, pi/3], the resulting (0,0,gamma)-hexarotor GTM is fully "
             "robust."})},
      {"000-table2", RowKind::kFast, "Table II: roles of alpha, beta, gamma", table_two_row},
      {"000-table2-airframes", RowKind::kFast, "Table II on the shipped hexarotors, one and two losses", table_two_airframes_row},
      {"000-eq40-44", RowKind::kFast, "eqs. 40-44: det(G2 G2^T)", determinants_row},
      {"001-eq7.3", RowKind::kFast, "thesis eq. 7.3: F of the tilted quadrotor", thesis_f_row},
      {"003-eq6", RowKind::kFast, "seed 003 eq. 6: dual-tilt singularities on a sweep", dual_tilt_row},
      {"003-energy", RowKind::kFast, "seed 003 Sec. IV: 1.6933 kJ on the paper's trajectory", energy_row},
  };
}

}  // namespace hil::reproduce
