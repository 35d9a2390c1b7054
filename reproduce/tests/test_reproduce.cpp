// The fast rows of `hil reproduce` against the papers' values, typed in here from the paper text
// (independent of the row table): each row's machine-readable values must be the paper's where
// the row says "agrees", and the energy row must say why it differs.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "hil/reproduce/rows.hpp"

using hil::reproduce::Row;

namespace {

std::map<std::string, Row> fast_rows_computed() {
  hil::reproduce::Context c;
  c.airframes_dir = std::string(HIL_SOURCE_DIR) + "/airframes";
  c.drills_dir = std::string(HIL_SOURCE_DIR) + "/drills";
  std::map<std::string, Row> rows;
  for (const auto& d : hil::reproduce::fast_rows()) rows[d.id] = d.compute(c);
  return rows;
}

const std::map<std::string, Row>& rows() {
  static const std::map<std::string, Row> r = fast_rows_computed();
  return r;
}

}  // namespace

// Seed 000 Props. 5-8: star and alpha hexarotors fully vulnerable, beta and Y fully robust.
TEST(ReproduceFastRows, Props5to8OnTheShippedHexarotors) {
  const std::map<std::string, std::pair<std::string, std::string>> paper = {
      {"000-prop5", {"star-hex", "fully vulnerable"}},
      {"000-prop6", {"alpha-hex", "fully vulnerable"}},
      {"000-prop7", {"beta-hex", "fully robust"}},
      {"000-prop8", {"y-hex", "fully robust"}}};
  for (const auto& [id, expected] : paper) {
    SCOPED_TRACE(id);
    const Row& r = rows().at(id);
    EXPECT_EQ(r.data["airframe"], expected.first);
    EXPECT_EQ(r.data["ours"], expected.second);
    EXPECT_TRUE(r.agrees);
    // Def. 9: fully vulnerable = no single loss hoverable; fully robust = every one.
    int hoverable = 0;
    for (const auto& h : r.data["single_loss_hoverable"]) hoverable += h.get<bool>() ? 1 : 0;
    EXPECT_EQ(hoverable, expected.second == "fully robust" ? 6 : 0);
  }
}

// Seed 000 Table II: full actuation alpha/beta influential, gamma not; full robustness alpha
// not, beta/gamma influential.
TEST(ReproduceFastRows, TableTwoRoles) {
  const Row& r = rows().at("000-table2");
  const std::map<std::string, std::pair<std::string, std::string>> paper = {
      {"alpha", {"influential", "uninfluential"}}, {"beta", {"influential", "influential"}}, {"gamma", {"uninfluential", "influential"}}};
  ASSERT_EQ(r.data["cells"].size(), 3u);
  for (const auto& cell : r.data["cells"]) {
    const auto& e = paper.at(cell["angle"].get<std::string>());
    EXPECT_EQ(cell["full_actuation"]["ours"], e.first) << cell.dump();
    EXPECT_EQ(cell["full_robustness"]["ours"], e.second) << cell.dump();
  }
  EXPECT_TRUE(r.agrees);
}

// Table II on every shipped hexarotor: robust exactly when beta or gamma is non-zero (the
// Tilt-Hex, Sec. VI-A: fully robust); none fully robust to two losses (Sec. VIII).
TEST(ReproduceFastRows, TableTwoOnEveryShippedHexarotor) {
  const Row& r = rows().at("000-table2-airframes");
  const std::map<std::string, std::string> paper = {{"star-hex", "fully vulnerable"},
                                                    {"alpha-hex", "fully vulnerable"},
                                                    {"beta-hex", "fully robust"},
                                                    {"y-hex", "fully robust"},
                                                    {"tilt-hex", "fully robust"}};
  ASSERT_EQ(r.data["airframes"].size(), paper.size());
  for (const auto& a : r.data["airframes"]) {
    EXPECT_EQ(a["ours"], paper.at(a["airframe"].get<std::string>())) << a.dump();
    EXPECT_EQ(a["pairs"], 15);  // C(6, 2)
    EXPECT_LT(a["pairs_hoverable"].get<int>(), 15) << a.dump();
  }
  EXPECT_TRUE(r.agrees);
}

// Eqs. 40-44 and Prop. 8 (with c_tau^6): within 1e-9; thesis eq. 7.3 within its 4 decimals.
TEST(ReproduceFastRows, DeterminantsAndThesisF) {
  EXPECT_LE(rows().at("000-eq40-44").data["max_relative_difference"].get<double>(), 1e-9);
  EXPECT_TRUE(rows().at("000-eq40-44").agrees);
  EXPECT_LE(rows().at("001-eq7.3").data["max_abs_difference"].get<double>(), 0.5e-4 + 1e-12);
  EXPECT_TRUE(rows().at("001-eq7.3").agrees);
}

// Seed 003 eq. 6: the sweep's singular configurations are exactly those of (6); the critical
// angles of the text (Case 4 at arctan(c_f^tau / l), Case 3.1 at -arctan(l / c_f^tau)) belong to it.
TEST(ReproduceFastRows, DualTiltSingularities) {
  const Row& r = rows().at("003-eq6");
  EXPECT_EQ(r.data["mismatches"], 0);
  EXPECT_LE(r.data["max_det_difference_over_hadamard"].get<double>(), 1e-11);
  // With Table I's c_f^tau = 1.91e-2 m and l = 0.315 m: arctan(c/l) = 3.47 deg (Sec. IV).
  const double c = r.data["c_f_tau_m"].get<double>(), l = r.data["arm_m"].get<double>();
  EXPECT_NEAR(std::atan(c / l) * 180 / 3.14159265358979, 3.47, 0.01);
  // at least: alpha = 90 (Case 1) x every beta, beta = +-90 (Case 2) x every alpha, the 8 Case-3 points
  EXPECT_GE(r.data["rank_deficient"].get<int>(), 37 + 2 * 38 + 8);
  EXPECT_TRUE(r.agrees);
}

// Seed 003 Sec. IV: 1.6933 kJ. Our SI value is the hover power of Table I's motor, ~5x more;
// fed w in rev/s, eq. 12 lands near 1.69 kJ but below momentum theory's floor.
TEST(ReproduceFastRows, EnergyDiffersWithTheMeasuredReason) {
  const Row& r = rows().at("003-energy");
  constexpr double kPaperKJ = 1.6933;
  EXPECT_FALSE(r.agrees);
  const double si = r.data["ours_si_kJ"].get<double>(), rev = r.data["ours_w_in_revps_kJ"].get<double>();
  // Hover alone, by hand from Table I: w_h = 2 pi sqrt(mg / (6 c_f)) = 395.48 rad/s (c_f per (rev/s)^2),
  // i = (T_f + c_tau (w_h/2pi)^2 + D_f w_h) / K_T = 15.46 A, e = R i + K_E w_h = 6.05 V: 93.5 W per
  // motor, 6 x 15 s = 8.4 kJ; the flight lifts 8 m on top (m g h = 0.19 kJ at the shaft).
  EXPECT_GT(si, 8.4);
  EXPECT_LT(si, 9.6);
  EXPECT_NEAR(r.data["hover_speed_radps"].get<double>(), 395.483, 0.1);
  EXPECT_NEAR(rev, kPaperKJ, 0.2 * kPaperKJ);
  EXPECT_LT(r.data["shaft_power_per_rotor_revps_W"].get<double>(), r.data["ideal_hover_power_per_rotor_W"].get<double>());
  EXPECT_GT(r.data["shaft_power_per_rotor_si_W"].get<double>(), r.data["ideal_hover_power_per_rotor_W"].get<double>());
  EXPECT_NE(r.reason.find("rev/s"), std::string::npos);
  // "the total energy consumed was 1.6933 kJ (2.6404 kJ)": the tilted (55, 15 deg) flight costs more.
  EXPECT_GT(r.data["ours_tilted_si_kJ"].get<double>(), si);
  EXPECT_GT(r.data["ours_tilted_w_in_revps_kJ"].get<double>(), rev);
}

// The report: JSON counts and an offline HTML page with one row per result.
TEST(ReproduceFastRows, JsonAndHtml) {
  std::vector<Row> list;
  for (const auto& [id, r] : rows()) list.push_back(r);
  const nlohmann::json j = hil::reproduce::rows_json(list);
  EXPECT_EQ(j["rows"].size(), list.size());
  EXPECT_EQ(j["agree"].get<int>() + j["differ"].get<int>(), static_cast<int>(list.size()));
  const std::string html = hil::reproduce::render_reproduce_html(list);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("http"), std::string::npos);  // nothing from the network
  for (const Row& r : list) EXPECT_NE(html.find(r.id), std::string::npos) << r.id;
}
