// Loading airframes: every shipped file loads; every bad input is refused with a
// message that names the file, the line and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <numbers>
#include <string>

#include "hil/config/airframe_file.hpp"

using namespace hil;
using config::ConfigError;

namespace {

const std::string kAirframes = std::string(HIL_SOURCE_DIR) + "/airframes";

const char* kGood = R"(name: t
mass_kg: 1.5
inertia_kgm2: [0.02, 0.02, 0.04]
propulsion:
  c_f_Ns2: 1.0e-5
  c_tau_Nms2: 2.0e-7
  min_speed_radps: 0
  max_speed_radps: 900
generator:
  type: hexarotor
  alpha_deg: 10
  arm_length_m: 0.3
)";

// The error message of loading `text`, or "" when it loads.
std::string error_of(const std::string& text) {
  try {
    config::load_airframe_text(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST(AirframeFile, EveryShippedAirframeLoads) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(kAirframes)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const auto af = config::load_airframe_file(e.path().string());
    EXPECT_EQ(af.airframe.name, e.path().stem().string());
    EXPECT_GE(af.airframe.n_rotors(), 4);
    EXPECT_FALSE(af.airframe.description.empty());
    ++count;
  }
  EXPECT_GE(count, 8);
}

TEST(AirframeFile, GoodTextLoadsWithDefaults) {
  const auto af = config::load_airframe_text(kGood, "good.yaml");
  EXPECT_EQ(af.airframe.n_rotors(), 6);
  EXPECT_DOUBLE_EQ(af.airframe.gravity_mps2, 9.81);
  EXPECT_DOUBLE_EQ(af.airframe.rotors[0].time_constant_s, 0.005);
  EXPECT_EQ(af.airframe.rotors[0].spin, core::SpinDirection::kCw);  // seed 000 default
  ASSERT_TRUE(af.generator.has_value());
  EXPECT_STREQ(config::family_name(af.generator->geometry), "hexarotor");
}

TEST(AirframeFile, FullInertiaMatrixIsAccepted) {
  const auto af =
      config::load_airframe_text(replace(kGood, "[0.02, 0.02, 0.04]", "[[0.02, 0.001, 0], [0.001, 0.02, 0], [0, 0, 0.04]]"), "x");
  EXPECT_DOUBLE_EQ(af.airframe.J_B_kgm2(0, 1), 0.001);
}

TEST(AirframeFile, MalformedYamlNamesFileAndLine) {
  const std::string e = error_of("mass_kg: 1\ninertia_kgm2: [1, 2\n");
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
}

TEST(AirframeFile, UnknownKeyIsRefusedWithLineAndField) {
  const std::string e = error_of(replace(kGood, "  alpha_deg: 10\n", "  alpha_deg: 10\n  alpah_deg: 3\n"));
  EXPECT_NE(e.find("bad.yaml:12: field 'generator.alpah_deg': unknown key"), std::string::npos) << e;
}

TEST(AirframeFile, MissingFieldIsNamed) {
  const std::string e = error_of(replace(kGood, "mass_kg: 1.5\n", ""));
  EXPECT_NE(e.find("field 'mass_kg': missing"), std::string::npos) << e;
  EXPECT_NE(error_of(replace(kGood, "  arm_length_m: 0.3\n", "")).find("'generator.arm_length_m': missing"), std::string::npos);
}

TEST(AirframeFile, NonFiniteValueIsRefused) {
  const std::string e = error_of(replace(kGood, "mass_kg: 1.5", "mass_kg: .nan"));
  EXPECT_NE(e.find("bad.yaml:2: field 'mass_kg': must be a finite number, got '.nan'"), std::string::npos) << e;
  EXPECT_NE(error_of(replace(kGood, "max_speed_radps: 900", "max_speed_radps: .inf")).find("finite"), std::string::npos);
}

TEST(AirframeFile, NotANumberIsRefused) {
  const std::string e = error_of(replace(kGood, "mass_kg: 1.5", "mass_kg: heavy"));
  EXPECT_NE(e.find("field 'mass_kg': expected a number, got 'heavy'"), std::string::npos) << e;
}

TEST(AirframeFile, OutOfRangeValuesAreRefused) {
  EXPECT_NE(error_of(replace(kGood, "mass_kg: 1.5", "mass_kg: 0")).find("bad.yaml:2: field 'mass_kg': mass must be within"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "max_speed_radps: 900", "max_speed_radps: -5"))
                .find("field 'propulsion.max_speed_radps': must be above min_speed_radps (0), got -5"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "[0.02, 0.02, 0.04]", "[0.02, -0.02, 0.04]")).find("positive definite"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "c_f_Ns2: 1.0e-5", "c_f_Ns2: 0")).find("'propulsion.c_f_Ns2'"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "alpha_deg: 10", "alpha_deg: 120")).find("'generator.alpha_deg': tilt angle"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "  alpha_deg: 10\n", "  gamma_deg: 75\n")).find("'generator.gamma_deg'"), std::string::npos);
}

TEST(AirframeFile, RotorCountBelowOneIsRefused) {
  std::string text = replace(kGood, "type: hexarotor", "type: tilted_multirotor\n  n: 0");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("bad.yaml:11: field 'generator.n': rotor count must be a whole number from 1 to 16, got 0"), std::string::npos)
      << e;
  EXPECT_NE(error_of(replace(kGood, "type: hexarotor", "type: tilted_multirotor\n  n: 2.5")).find("whole number"),
            std::string::npos);
}

TEST(AirframeFile, ExplicitRotorsAreValidated) {
  const std::string base = R"(mass_kg: 1
inertia_kgm2: [0.01, 0.01, 0.02]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
rotors:
  - {position_m: [0.2, 0, 0], axis: [0, 0, 1], spin: ccw}
  - {position_m: [-0.2, 0, 0], axis: [0, 0, 2], spin: cw, max_speed_radps: 800}
)";
  const auto af = config::load_airframe_text(base, "x.yaml");
  ASSERT_EQ(af.airframe.n_rotors(), 2);
  EXPECT_FALSE(af.generator.has_value());
  EXPECT_DOUBLE_EQ(af.airframe.rotors[1].z_B.norm(), 1.0);
  EXPECT_DOUBLE_EQ(af.airframe.rotors[1].max_speed_radps, 800.0);
  EXPECT_DOUBLE_EQ(af.airframe.rotors[0].max_speed_radps, 900.0);

  EXPECT_NE(error_of(replace(base, "axis: [0, 0, 2]", "axis: [0, 0, 0]"))
                .find("bad.yaml:6: field 'rotors[1].axis': spin axis must be non-zero"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "spin: cw", "spin: left")).find("'rotors[1].spin': expected 'ccw' or 'cw', got 'left'"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "max_speed_radps: 800", "max_speed_radps: 800, min_speed_radps: 900"))
                .find("'rotors[1].max_speed_radps'"),
            std::string::npos);
  EXPECT_NE(error_of(replace(base, "axis: [0, 0, 1]", "axis: [0, 1]")).find("'rotors[0].axis': expected a list of 3"),
            std::string::npos);
  // Without shared propulsion every rotor must give its own.
  EXPECT_NE(error_of(replace(base, "propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}\n", ""))
                .find("'rotors[0].c_f_Ns2': missing"),
            std::string::npos);
}

TEST(AirframeFile, GeneratorAndRotorsAreExclusive) {
  const std::string both = std::string(kGood) + "rotors:\n  - {position_m: [0, 0, 0], axis: [0, 0, 1], spin: cw}\n";
  EXPECT_NE(error_of(both).find("exactly one of"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "type: hexarotor", "type: octocopter")).find("unknown generator 'octocopter'"),
            std::string::npos);
}

TEST(AirframeFile, WrongShapesAreRefusedNotCrashed) {
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("- 1\n- 2\n").find("expected a mapping"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "mass_kg: 1.5", "mass_kg: [1, 2]")).find("'mass_kg': expected a number"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "name: t", "name: {a: 1}")).find("'name': expected a string"), std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "generator:\n", "generator: 5\nx:\n")).find("unknown key"), std::string::npos);
}

TEST(AirframeFile, MissingFileIsReported) {
  try {
    config::load_airframe_file("/nonexistent/af.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/af.yaml: cannot open"), std::string::npos);
  }
}

TEST(AirframeFile, ResolveNamesAndPaths) {
  EXPECT_EQ(config::resolve_airframe("tilt-hex", kAirframes), kAirframes + "/tilt-hex.yaml");
  EXPECT_EQ(config::resolve_airframe("my/own.yaml", kAirframes), "my/own.yaml");
  try {
    config::resolve_airframe("nope", kAirframes);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown airframe 'nope'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tilt-hex"), std::string::npos);
  }
}

TEST(AirframeFile, SetGeneratorParameterRegeneratesAndValidates) {
  auto af = config::load_airframe_text(kGood, "good.yaml");
  config::set_generator_parameter(af, "beta", 20.0);
  EXPECT_NEAR(af.airframe.rotors[0].z_B.x(), std::sin(20.0 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_THROW(config::set_generator_parameter(af, "beta", 95.0), ConfigError);
  EXPECT_THROW(config::set_generator_parameter(af, "phi", 10.0), ConfigError);  // not a hexarotor key
}

// Issue 11: huge and tiny spin axes. The direction of [0, 1e308, 1e308] is (0, 1, 1)/sqrt 2
// (its Euclidean norm overflows to inf, the old normalisation gave a zero axis), and that
// of [0, 0, 1e-300] is e3 (its squared norm underflows to 0).
TEST(AirframeFile, HugeAndTinyAxesNormaliseWithoutOverflow) {
  const std::string base = R"(mass_kg: 1
inertia_kgm2: [0.01, 0.01, 0.02]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
rotors:
  - {position_m: [0.2, 0, 0], axis: [0, 1e308, 1e308], spin: ccw}
  - {position_m: [-0.2, 0, 0], axis: [0, 0, 1e-300], spin: cw}
  - {position_m: [0, 0.2, 0], axis: [-4e-320, 0, 4e-320], spin: cw}
)";
  const auto af = config::load_airframe_text(base, "x.yaml");
  ASSERT_EQ(af.airframe.n_rotors(), 3);
  const double h = std::sqrt(0.5);
  EXPECT_LT((af.airframe.rotors[0].z_B - Eigen::Vector3d(0, h, h)).norm(), 1e-15);
  EXPECT_EQ(af.airframe.rotors[1].z_B, Eigen::Vector3d(0, 0, 1));
  EXPECT_LT((af.airframe.rotors[2].z_B - Eigen::Vector3d(-h, 0, h)).norm(), 1e-15);
  for (const auto& r : af.airframe.rotors) EXPECT_NEAR(r.z_B.norm(), 1.0, 1e-15);
}

TEST(AirframeFile, ZeroAxisMessageShowsTheValueGiven) {
  const std::string base = R"(mass_kg: 1
inertia_kgm2: [0.01, 0.01, 0.02]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
rotors:
  - {position_m: [0.2, 0, 0], axis: [0, 0, 1], spin: ccw}
  - {position_m: [-0.2, 0, 0], axis: [0.0, -0, 0e5], spin: cw}
)";
  const std::string e = error_of(base);
  EXPECT_NE(e.find("bad.yaml:6: field 'rotors[1].axis': spin axis must be non-zero, got [0.0, -0, 0e5]"), std::string::npos) << e;
  // Overflowing components are not a zero axis, and an infinite one is refused as such.
  EXPECT_NE(error_of(replace(base, "[0.0, -0, 0e5]", "[0, .inf, 0]"))
                .find("bad.yaml:6: field 'rotors[1].axis[1]': must be a finite number, got '.inf'"),
            std::string::npos);
}

namespace {
// Expects loading kGood with `from` replaced by `to` to fail with a message that contains
// each of `parts` (the file:line, the field and the value).
void expect_refused(const std::string& base, const std::string& from, const std::string& to,
                    std::initializer_list<std::string> parts) {
  const std::string e = error_of(replace(base, from, to));
  EXPECT_FALSE(e.empty()) << to << " was accepted";
  for (const std::string& p : parts) EXPECT_NE(e.find(p), std::string::npos) << "'" << p << "' not in: " << e;
}
}  // namespace

// Issue 11: absurd physical values are refused, naming file:line, field and value, so that
// every derived number (weight_N = m g, thrusts, F1, F2, hover speeds) stays finite.
TEST(AirframeFile, AbsurdPhysicalValuesAreRefusedWithFileLineFieldAndValue) {
  // mass 1e308 kg: m g overflows to inf (weight_N was printed as null).
  EXPECT_TRUE(std::isinf(1e308 * 9.81));
  expect_refused(kGood, "mass_kg: 1.5", "mass_kg: 1e308", {"bad.yaml:2: field 'mass_kg': mass must be within", "got 1e+308"});
  expect_refused(kGood, "mass_kg: 1.5", "mass_kg: 1e-300", {"bad.yaml:2: field 'mass_kg'", "got 1e-300"});
  expect_refused(kGood, "mass_kg: 1.5", "mass_kg: -2", {"bad.yaml:2: field 'mass_kg'", "got -2"});
  expect_refused(kGood, "mass_kg: 1.5", "mass_kg: 1.5\ngravity_mps2: 1e300",
                 {"bad.yaml:3: field 'gravity_mps2': gravity must be within", "got 1e+300"});
  expect_refused(kGood, "[0.02, 0.02, 0.04]", "[1e300, 1e300, 1e300]",
                 {"bad.yaml:3: field 'inertia_kgm2': principal moments of inertia must be within", "1e+300"});
  expect_refused(kGood, "[0.02, 0.02, 0.04]", "[0.02, 1e-30, 0.04]", {"bad.yaml:3: field 'inertia_kgm2'", "1e-30"});
  expect_refused(kGood, "arm_length_m: 0.3", "arm_length_m: 1e300",
                 {"bad.yaml:12: field 'generator.arm_length_m': arm length must be within", "got 1e+300"});
  expect_refused(kGood, "arm_length_m: 0.3", "arm_length_m: 1e-200",
                 {"bad.yaml:12: field 'generator.arm_length_m'", "got 1e-200"});
  expect_refused(kGood, "c_f_Ns2: 1.0e-5", "c_f_Ns2: 1e300",
                 {"bad.yaml:5: field 'propulsion.c_f_Ns2': thrust coefficient must be within", "got 1e+300"});
  expect_refused(kGood, "c_f_Ns2: 1.0e-5", "c_f_Ns2: -1e-5", {"bad.yaml:5: field 'propulsion.c_f_Ns2'", "got -1e-05"});
  expect_refused(kGood, "c_tau_Nms2: 2.0e-7", "c_tau_Nms2: 1e300",
                 {"bad.yaml:6: field 'propulsion.c_tau_Nms2': drag coefficient", "got 1e+300"});
  expect_refused(kGood, "c_tau_Nms2: 2.0e-7", "c_tau_Nms2: 0", {"bad.yaml:6: field 'propulsion.c_tau_Nms2'", "got 0"});
  expect_refused(kGood, "max_speed_radps: 900", "max_speed_radps: 1e200",
                 {"bad.yaml:8: field 'propulsion.max_speed_radps': max speed must be within", "got 1e+200"});
  expect_refused(kGood, "min_speed_radps: 0", "min_speed_radps: -1",
                 {"bad.yaml:7: field 'propulsion.min_speed_radps'", "got -1"});
  expect_refused(kGood, "max_speed_radps: 900", "max_speed_radps: 900\n  time_constant_s: 1e9",
                 {"bad.yaml:9: field 'propulsion.time_constant_s': motor time constant must be within", "got 1000000000"});
  expect_refused(kGood, "  alpha_deg: 10\n", "  alpha_deg: 10\n  coaxial_offset_m: 1e300\n",
                 {"bad.yaml:12: field 'generator.coaxial_offset_m'", "got 1e+300"});
  expect_refused(kGood, "arm_length_m: 0.3\n", "arm_length_m: 0.3\ncontroller: {k_p: 1e300}\n",
                 {"bad.yaml:13: field 'controller.k_p'", "got 1e+300"});

  // Explicit rotors: a position far out, and per-rotor coefficients.
  const std::string rotors = R"(mass_kg: 1
inertia_kgm2: [0.01, 0.01, 0.02]
propulsion: {c_f_Ns2: 1.0e-5, c_tau_Nms2: 2.0e-7, max_speed_radps: 900}
rotors:
  - {position_m: [0.2, 0, 0], axis: [0, 0, 1], spin: ccw}
  - {position_m: [-0.2, 0, 0], axis: [0, 0, 1], spin: cw}
)";
  expect_refused(rotors, "[-0.2, 0, 0]", "[-0.2, 1e300, 0]",
                 {"bad.yaml:6: field 'rotors[1].position_m': every coordinate must be within", "1e+300"});
  expect_refused(rotors, "spin: cw}", "spin: cw, c_f_Ns2: 1e300}", {"bad.yaml:6: field 'rotors[1].c_f_Ns2'", "got 1e+300"});
}

// Every number the analysis and the JSON schema derive from an accepted airframe is finite,
// at the extremes of every range (docs/airframes.md, "Limits").
TEST(AirframeFile, ExtremeAcceptedValuesGiveFiniteDerivedNumbers) {
  const std::string big = R"(mass_kg: 1e5
inertia_kgm2: [1e6, 1e6, 1e6]
gravity_mps2: 100
propulsion: {c_f_Ns2: 100, c_tau_Nms2: 100, max_speed_radps: 1e5, time_constant_s: 10}
rotors:
  - {position_m: [100, -100, 100], axis: [0, 1e308, 1e308], spin: ccw}
  - {position_m: [-100, 100, -100], axis: [0, 0, 1e-300], spin: cw}
)";
  const auto af = config::load_airframe_text(big, "big.yaml");
  EXPECT_TRUE(std::isfinite(af.airframe.weight_N()));
  EXPECT_DOUBLE_EQ(af.airframe.weight_N(), 1e7);
  for (const auto& r : af.airframe.rotors) {
    EXPECT_TRUE(std::isfinite(r.c_f_Ns2 * r.max_input()));
    EXPECT_TRUE(std::isfinite(r.c_f_Ns2 * r.max_input() * r.p_B_m.norm()));
    EXPECT_TRUE(r.z_B.allFinite());
  }
  const auto small = config::load_airframe_text(
      replace(replace(big, "mass_kg: 1e5", "mass_kg: 1e-4"), "[1e6, 1e6, 1e6]", "[1e-12, 1e-12, 1e-12]"), "small.yaml");
  EXPECT_GT(small.airframe.weight_N(), 0.0);
  EXPECT_TRUE(small.airframe.J_B_kgm2.inverse().allFinite());
}

// Issue 13: the failed controller's allocation, `thesis` (default) or `limits`.
TEST(AirframeFile, FailsafeAllocationIsThesisOrLimits) {
  EXPECT_EQ(config::load_airframe_text(kGood, "a.yaml").failsafe.allocation, core::AllocationMethod::kThesis);
  const auto limits = config::load_airframe_text(std::string(kGood) + "failsafe: {allocation: limits}\n", "a.yaml");
  EXPECT_EQ(limits.failsafe.allocation, core::AllocationMethod::kLimits);
  const std::string e = error_of(std::string(kGood) + "failsafe:\n  allocation: lp\n");
  EXPECT_NE(e.find("bad.yaml:14"), std::string::npos) << e;
  EXPECT_NE(e.find("failsafe.allocation"), std::string::npos) << e;
  EXPECT_NE(e.find("expected thesis or limits, got 'lp'"), std::string::npos) << e;
}

// A flag that is not true or false names its field and value (it used to be yaml-cpp's bare
// "bad conversion").
TEST(AirframeFile, AFlagThatIsNotTrueOrFalseIsNamed) {
  EXPECT_TRUE(config::load_airframe_text(std::string(kGood) + "failsafe: {hold_position_on_failure: yes}\n", "a.yaml")
                  .failsafe.hold_position_on_failure);  // YAML 1.1's yes/no, as yaml-cpp reads them
  EXPECT_EQ(error_of(std::string(kGood) + "failsafe:\n  hold_position_on_failure: maybe\n"),
            "bad.yaml:14: field 'failsafe.hold_position_on_failure': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of(std::string(kGood) + "failsafe:\n  hold_position_on_failure: [1]\n"),
            "bad.yaml:14: field 'failsafe.hold_position_on_failure': expected true or false");
}

// campaigns/airframes/*-limits.yaml are the shipped airframes with `failsafe: {allocation: limits}`.
TEST(AirframeFile, LimitsCampaignAirframesAreTheShippedOnesWithTheLimitsAllocation) {
  for (const std::string a : {"tilt-hex", "star-hex", "beta-hex", "y-hex"}) {
    const auto base = config::load_airframe_file(kAirframes + "/" + a + ".yaml");
    const auto v = config::load_airframe_file(std::string(HIL_SOURCE_DIR) + "/campaigns/airframes/" + a + "-limits.yaml");
    EXPECT_EQ(v.airframe.name, a + "-limits");
    EXPECT_EQ(v.failsafe.allocation, core::AllocationMethod::kLimits);
    EXPECT_EQ(base.failsafe.allocation, core::AllocationMethod::kThesis);
    EXPECT_EQ(v.airframe.mass_kg, base.airframe.mass_kg);
    EXPECT_EQ(v.airframe.J_B_kgm2, base.airframe.J_B_kgm2);
    EXPECT_EQ(v.controller.gains.k_R, base.controller.gains.k_R);
    EXPECT_EQ(v.controller.gains.k_omega, base.controller.gains.k_omega);
    ASSERT_EQ(v.airframe.n_rotors(), base.airframe.n_rotors());
    for (int i = 0; i < base.airframe.n_rotors(); ++i) {
      const auto &r = v.airframe.rotors[static_cast<size_t>(i)], &b = base.airframe.rotors[static_cast<size_t>(i)];
      EXPECT_EQ(r.p_B_m, b.p_B_m);
      EXPECT_EQ(r.z_B, b.z_B);
      EXPECT_EQ(r.c_f_Ns2, b.c_f_Ns2);
      EXPECT_EQ(r.c_tau_Nms2, b.c_tau_Nms2);
      EXPECT_EQ(r.min_speed_radps, b.min_speed_radps);
      EXPECT_EQ(r.max_speed_radps, b.max_speed_radps);
      EXPECT_EQ(r.spin, b.spin);
    }
  }
}
