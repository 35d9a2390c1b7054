// `hil analyze` end to end: the binary's text, JSON, sweep CSV and error messages.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include "test_util.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

using hil::test::Result;
Result run(const std::string& args, const std::string& cwd = "") { return hil::test::run_hil(args, cwd); }

nlohmann::json run_json(const std::string& args) {
  const Result r = run("analyze " + args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return nlohmann::json::parse(r.out);
}

// Removed when the test process ends, pass or fail (test_util.hpp).
std::filesystem::path temp_dir() { return hil::test::scratch_dir("hil-cli"); }

}  // namespace

TEST(CliAnalyze, TextReportShowsTheVerdicts) {
  const Result r = run("analyze tilt-hex");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("rank F1 = 3, rank F2 = 3, rank F = 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("UC (un-coupled), D3 fully actuated"), std::string::npos);
  EXPECT_NE(r.out.find("statically hoverable: YES"), std::string::npos);
  EXPECT_NE(r.out.find("robustness: fully robust (6 of 6"), std::string::npos);
}

TEST(CliAnalyze, JsonHasTheDocumentedFields) {
  const auto j = run_json("tilt-hex");
  for (const char* key :
       {"n_rotors", "rank_F1", "rank_F2", "rank_F", "coupling", "free_force_dim", "statically_hoverable", "hover_margin",
        "preferential_direction", "hover_speeds_radps", "rotor_loss", "robustness", "F1", "F2"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["n_rotors"], 6);
  EXPECT_EQ(j["coupling"], "UC");
  EXPECT_EQ(j["free_force_dim"], 3);
  EXPECT_EQ(j["robustness"], "fully robust");
  EXPECT_EQ(j["rotor_loss"].size(), 6u);
  EXPECT_EQ(j["F1"].size(), 3u);
  EXPECT_EQ(j["F1"][0].size(), 6u);
  EXPECT_EQ(j["hover_speeds_radps"].size(), 6u);
}

// The shipped airframes carry the verdicts of seed 000 Props. 5-8 and the thesis.
TEST(CliAnalyze, ShippedAirframesMatchThePapers) {
  EXPECT_EQ(run_json("star-hex")["robustness"], "fully vulnerable");
  EXPECT_EQ(run_json("alpha-hex")["robustness"], "fully vulnerable");
  EXPECT_EQ(run_json("beta-hex")["robustness"], "fully robust");
  EXPECT_EQ(run_json("y-hex")["robustness"], "fully robust");
  EXPECT_EQ(run_json("star-hex")["statically_hoverable"], true);  // Prop. 2
  const auto quad = run_json("tilted-quad");
  EXPECT_EQ(quad["coupling"], "PC");
  EXPECT_EQ(quad["free_force_dim"], 1);
  EXPECT_EQ(quad["rank_F"], 4);
  const auto& d = quad["preferential_direction"];
  EXPECT_NEAR(d[2].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(run_json("quad-x")["coupling"], "UC");
  EXPECT_EQ(run_json("fast-hex")["rank_F"], 6);
}

TEST(CliAnalyze, LoseRemovesRotorsAndPairsListsDoubleLosses) {
  const auto j = run_json("tilt-hex --lose 1,4 --pairs");
  EXPECT_EQ(j["failed_rotors"], nlohmann::json({1, 4}));
  EXPECT_EQ(j["F1"][0].size(), 4u);
  EXPECT_EQ(j["statically_hoverable"], true);  // the Tilt-Hex recovery: opposite pair stopped
  EXPECT_EQ(j["rotor_loss"].size(), 4u);
  EXPECT_EQ(j["pair_loss"].size(), 6u);
  EXPECT_EQ(j["hover_speeds_radps"][0], 0.0);
  const auto one = run_json("star-hex --lose 2");
  EXPECT_EQ(one["statically_hoverable"], false);
}

TEST(CliAnalyze, SweepPrintsTableAndWritesCsv) {
  const auto dir = temp_dir();
  const Result r = run("analyze --family hexarotor --sweep beta=-60:60:5 --alpha 0 --gamma 0", dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto csv_path = dir / "sweep-hexarotor-beta.csv";
  ASSERT_TRUE(std::filesystem::exists(csv_path));
  std::ifstream in(csv_path);
  std::string line;
  int rows = 0;
  bool zero_is_vulnerable = false, twenty_is_robust = false;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("beta,", 0), 0u);
  while (std::getline(in, line)) {
    ++rows;
    if (line.rfind("0,", 0) == 0) zero_is_vulnerable = line.find("fully vulnerable") != std::string::npos;
    if (line.rfind("20,", 0) == 0) twenty_is_robust = line.find("fully robust") != std::string::npos;
  }
  EXPECT_EQ(rows, 25);
  EXPECT_TRUE(zero_is_vulnerable);  // Prop. 5
  EXPECT_TRUE(twenty_is_robust);    // Prop. 7
  EXPECT_NE(r.out.find("wrote sweep-hexarotor-beta.csv"), std::string::npos);
  // Only the CSV: the scratch directory is the process' and the tests after this one write there.
  std::filesystem::remove(csv_path);
}

TEST(CliAnalyze, BadInputsGiveClearErrors) {
  auto r = run("analyze no-such-frame");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown airframe 'no-such-frame'"), std::string::npos) << r.out;
  r = run("analyze tilt-hex --lose 7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--lose 7: tilt-hex has rotors 1 to 6"), std::string::npos) << r.out;
  r = run("analyze --family hexarotor --sweep beta=10:0:5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("START <= STOP"), std::string::npos) << r.out;
  r = run("analyze --family hexarotor --sweep delta=0:10:5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("'delta' is not a numeric parameter"), std::string::npos) << r.out;

  const auto dir = temp_dir();
  std::ofstream(dir / "broken.yaml") << "mass_kg: -1\ninertia_kgm2: [1, 1, 1]\n";
  r = run("analyze " + (dir / "broken.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("broken.yaml:1: field 'mass_kg': mass must be within [0.0001, 100000] kg, got -1"), std::string::npos)
      << r.out;
}

// Issue 11: an axis whose Euclidean norm overflows is a direction like any other, and a mass
// whose weight would overflow is refused (weight_N was printed as null).
TEST(CliAnalyze, HugeNumbersInAnAirframeNeverGiveNullOrZero) {
  const auto dir = temp_dir();
  const std::string quad = R"(mass_kg: 1.5
inertia_kgm2: [0.029125, 0.029125, 0.055225]
propulsion: {c_f_Ns2: 8.55e-6, c_tau_Nms2: 1.368e-7, max_speed_radps: 1100}
rotors:
  - {position_m: [0.159, -0.159, 0.0], axis: [0, 0, 1e308], spin: ccw}
  - {position_m: [-0.159, 0.159, 0.0], axis: [0, 0, 1], spin: ccw}
  - {position_m: [0.159, 0.159, 0.0], axis: [0, 0, 1e-300], spin: cw}
  - {position_m: [-0.159, -0.159, 0.0], axis: [0, 0, 1], spin: cw}
)";
  std::ofstream(dir / "quad.yaml") << quad;
  const auto j = run_json((dir / "quad.yaml").string());
  // Each rotor's thrust column is c_f e3: no rotor silently produces nothing.
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(j["F1"][2][i].get<double>(), 8.55e-6) << i;
    EXPECT_NEAR(j["hover_speeds_radps"][i].get<double>(), std::sqrt(1.5 * 9.81 / (4 * 8.55e-6)), 1e-6) << i;
  }
  EXPECT_EQ(j["statically_hoverable"], true);
  EXPECT_NEAR(j["weight_N"].get<double>(), 1.5 * 9.81, 1e-12);

  std::string heavy = quad;
  heavy.replace(0, std::string("mass_kg: 1.5").size(), "mass_kg: 1e308");
  std::ofstream(dir / "heavy.yaml") << heavy;
  const Result r = run("analyze " + (dir / "heavy.yaml").string() + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("heavy.yaml:1: field 'mass_kg': mass must be within [0.0001, 100000] kg, got 1e+308"), std::string::npos)
      << r.out;
}

// Issue 11: the alpha-hex without rotor 1 (or 4) fails (26) and holds (28). ker F2 then
// forces u_1 = u_4 = 0, u_5 = u_2, u_6 = u_3 (see core/tests/test_analysis.cpp for the
// derivation), the leximin input is (0, 1/4, 1/4, 0, 1/4, 1/4) and d* is
// (0, sin 35 deg / 2, cos 35 deg) normalised, not a vertex of the (28) LP.
TEST(CliAnalyze, PreferentialDirectionWithoutPositiveKernelIsTheDocumentedOne) {
  const double a = 35.0 * 3.14159265358979323846 / 180.0;
  const double norm = std::sqrt(std::pow(std::sin(a) / 2, 2) + std::pow(std::cos(a), 2));
  const std::array<double, 3> d = {0.0, std::sin(a) / 2 / norm, std::cos(a) / norm};
  for (const char* lose : {"1", "4"}) {
    SCOPED_TRACE(std::string("--lose ") + lose);
    const auto j = run_json(std::string("alpha-hex --lose ") + lose);
    EXPECT_EQ(j["conditions"]["positive_kernel"], false);
    EXPECT_EQ(j["conditions"]["force_in_kernel"], true);
    ASSERT_TRUE(j["preferential_direction"].is_array()) << j.dump();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["preferential_direction"][k].get<double>(), d[k], 1e-9) << k;
    const std::array<double, 6> u = {0, 0.25, 0.25, 0, 0.25, 0.25};
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(j["u_bar"][i].get<double>(), u[i], 1e-9) << i;
    // And d* = F1 u_bar / |F1 u_bar| from the printed F1 (healthy columns) and u_bar.
    std::array<double, 3> f = {0, 0, 0};
    const auto& healthy = j["healthy_rotors"];
    for (size_t c = 0; c < healthy.size(); ++c) {
      for (int k = 0; k < 3; ++k) f[k] += j["F1"][k][c].get<double>() * j["u_bar"][healthy[c].get<int>() - 1].get<double>();
    }
    const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k] / fn, d[k], 1e-9) << k;
  }
}

TEST(CliAnalyze, HelpExplainsTheCommand) {
  const Result r = run("analyze --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--lose"), std::string::npos);
  EXPECT_NE(r.out.find("--sweep"), std::string::npos);
}
