// Drill and campaign files (docs/drills.md): the defaults of the docs' tables, each key read
// once, and every problem named by file, line and field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "hil/config/airframe_file.hpp"
#include "hil/config/campaign_file.hpp"
#include "hil/config/drill_file.hpp"
#include "config_test_util.hpp"

using namespace hil;
using namespace hil::config;
namespace fs = std::filesystem;

namespace {

const std::string kAirframes = std::string(HIL_SOURCE_DIR) + "/airframes";

}  // namespace

TEST(DrillFile, AnAirframeAloneTakesTheDefaultsOfTheDocsTable) {
  const Scratch s;
  const DrillFile d = load_drill_file(s.write("my-drill.yaml", "airframe: tilt-hex\n"), kAirframes);
  EXPECT_EQ(d.name, "my-drill");  // the file stem
  EXPECT_EQ(d.airframe, kAirframes + "/tilt-hex.yaml");
  EXPECT_EQ(d.description, "");
  EXPECT_EQ(d.wiring, Wiring::kHil);
  EXPECT_EQ(d.time_mode, TimeMode::kLockstep);
  EXPECT_EQ(d.duration_s, 20.0);
  EXPECT_EQ(d.seed, 1u);
  EXPECT_EQ(d.start_W_m, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(d.reference_W_m, d.start_W_m);
  EXPECT_EQ(d.reference_rpy_deg, Eigen::Vector3d::Zero());
  EXPECT_FALSE(d.ideal_sensor);
  EXPECT_FALSE(d.ideal_motors);
  EXPECT_FALSE(d.stop_opposite.has_value());  // the airframe's policy
  EXPECT_FALSE(d.hold_position_on_failure.has_value());
  EXPECT_TRUE(d.faults.empty());
  EXPECT_FALSE(d.controller.given());
}

TEST(DrillFile, TheFailsafeSectionOverridesTheAirframesPolicyOnlyWhereGiven) {
  const Scratch s;
  const std::string af = "airframe: tilt-hex\n";
  const DrillFile both =
      load_drill_file(s.write("a.yaml", af + "failsafe: {stop_opposite: never, hold_position_on_failure: false}\n"), kAirframes);
  EXPECT_EQ(both.stop_opposite, core::StopOpposite::kNever);
  EXPECT_EQ(both.hold_position_on_failure, false);  // given, even though false
  const DrillFile one = load_drill_file(s.write("b.yaml", af + "failsafe:\n  stop_opposite: always\n"), kAirframes);
  EXPECT_EQ(one.stop_opposite, core::StopOpposite::kAlways);
  EXPECT_FALSE(one.hold_position_on_failure.has_value());
  EXPECT_EQ(load_drill_file(s.write("c.yaml", af + "failsafe: {stop_opposite: auto}\n"), kAirframes).stop_opposite,
            core::StopOpposite::kAuto);
}

TEST(DrillFile, EveryKeyIsRead) {
  const Scratch s;
  const DrillFile d = load_drill_file(
      s.write("d.yaml",
              "name: n1\ndescription: text\nairframe: y-hex\nwiring: sil\ntime_mode: realtime\nduration_s: 7.5\nseed: 42\n"
              "start_W_m: [1, 2, 3]\nreference_rpy_deg: [0, 10, 90]\nideal_sensor: true\nideal_motors: true\n"
              "faults:\n  - {at_s: 3, kind: rotor_fail, rotors: [2]}\n"
              "  - {at_s: 1, kind: rotor_degrade, rotors: [4], thrust_fraction: 0.5}\n"),
      kAirframes);
  EXPECT_EQ(d.name, "n1");
  EXPECT_EQ(d.description, "text");
  EXPECT_EQ(d.airframe, kAirframes + "/y-hex.yaml");
  EXPECT_EQ(d.wiring, Wiring::kSil);
  EXPECT_EQ(d.time_mode, TimeMode::kRealtime);
  EXPECT_EQ(d.duration_s, 7.5);
  EXPECT_EQ(d.seed, 42u);
  EXPECT_EQ(d.start_W_m, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(d.reference_W_m, Eigen::Vector3d(1, 2, 3));  // the start, when not given
  EXPECT_EQ(d.reference_rpy_deg, Eigen::Vector3d(0, 10, 90));
  EXPECT_TRUE(d.ideal_sensor && d.ideal_motors);
  ASSERT_EQ(d.faults.size(), 2u);  // sorted by time; rotors 0-based
  EXPECT_EQ(d.faults[0].kind, FaultKind::kRotorDegrade);
  EXPECT_EQ(d.faults[0].rotors, std::vector<int>{3});
  EXPECT_EQ(d.faults[0].value, 0.5);
  EXPECT_EQ(d.faults[1].t_s, 3.0);
  EXPECT_EQ(d.faults[1].rotors, std::vector<int>{1});
}

TEST(DrillFile, BadKeysAndValuesNameTheFileLineAndField) {
  const Scratch s;
  auto error = [&](const std::string& text) {
    const std::string path = s.write("bad.yaml", text);
    return error_of([&] { load_drill_file(path, kAirframes); }).substr(path.size());
  };
  const std::string af = "airframe: tilt-hex\nwiring: sil\n";
  EXPECT_EQ(error(af + "colour: red\n"),
            ":3: field 'colour': unknown key (allowed here: name, description, airframe, wiring, time_mode, duration_s, seed, "
            "start_W_m, reference_W_m, reference_rpy_deg, ideal_sensor, ideal_motors, failsafe, faults, controller)");
  EXPECT_EQ(error(af + "failsafe: {stop: never}\n"),
            ":3: field 'failsafe.stop': unknown key (allowed here: stop_opposite, hold_position_on_failure)");
  EXPECT_EQ(error(af + "failsafe: {stop_opposite: sometimes}\n"),
            ":3: field 'failsafe.stop_opposite': expected auto, always or never, got 'sometimes'");
  EXPECT_EQ(error("wiring: sil\n"), ":1: field 'airframe': missing (required)");
  EXPECT_EQ(error("airframe: tilt-hex\nwiring: can\n"), ":2: field 'wiring': expected hil or sil, got 'can'");
  EXPECT_EQ(error(af + "duration_s: 4000\n"), ":3: field 'duration_s': must be in (0, 3600] s, got 4000");
  EXPECT_EQ(error(af + "seed: 1.5\n"), ":3: field 'seed': must be a whole number >= 0, got 1.5");
  EXPECT_EQ(error(af + "start_W_m: [1, 2]\n"), ":3: field 'start_W_m': expected a list of 3 numbers [x, y, z]");
  EXPECT_EQ(error(af + "duration_s: 5\nfaults:\n  - {at_s: 9, kind: rotor_fail, rotors: [1]}\n"),
            ":5: field 'faults[0].at_s': at 9 s is not within the drill's 5 s");
  EXPECT_EQ(error(af + "faults:\n  - {at_s: 1, kind: can_loss, rate: 0.1}\n"),
            ":4: field 'faults[0].kind': can_loss needs the CAN bus: set wiring: hil");
}

TEST(CampaignFile, TheAirframesAloneTakeTheDefaultsOfTheDocsTable) {
  const Scratch s;
  const CampaignFile c = load_campaign_file(s.write("camp.yaml", "airframes: [tilt-hex, y-hex]\n"), kAirframes);
  EXPECT_EQ(c.name, "camp");
  EXPECT_EQ(c.airframes, (std::vector<std::string>{kAirframes + "/tilt-hex.yaml", kAirframes + "/y-hex.yaml"}));
  EXPECT_TRUE(c.single);  // losses: single
  EXPECT_FALSE(c.pairs);
  EXPECT_EQ(c.seeds, std::vector<std::uint64_t>{1});
  EXPECT_EQ(c.wiring, Wiring::kSil);
  EXPECT_EQ(c.time_mode, TimeMode::kLockstep);
  EXPECT_EQ(c.duration_s, 8.0);
  EXPECT_EQ(c.fault_at_s, 2.0);
  EXPECT_EQ(c.parallel, 2);
  EXPECT_FALSE(c.stop_opposite.has_value());  // each airframe's policy
  EXPECT_FALSE(c.controller.given());
}

TEST(CampaignFile, EveryKeyIsRead) {
  const Scratch s;
  const std::string base = "airframes: [tilt-hex]\n";
  const CampaignFile c = load_campaign_file(
      s.write("c.yaml", base + "name: c1\nlosses: both\nseeds: [3, 1]\nwiring: hil\ntime_mode: realtime\nduration_s: 20\n"
                               "fault_at_s: 9\nparallel: 7\nstop_opposite: never\n"),
      kAirframes);
  EXPECT_EQ(c.name, "c1");
  EXPECT_TRUE(c.single && c.pairs);
  EXPECT_EQ(c.seeds, (std::vector<std::uint64_t>{3, 1}));
  EXPECT_EQ(c.wiring, Wiring::kHil);
  EXPECT_EQ(c.time_mode, TimeMode::kRealtime);
  EXPECT_EQ(c.duration_s, 20.0);
  EXPECT_EQ(c.fault_at_s, 9.0);
  EXPECT_EQ(c.parallel, 7);
  EXPECT_EQ(c.stop_opposite, core::StopOpposite::kNever);
  const CampaignFile p = load_campaign_file(s.write("p.yaml", base + "losses: pairs\n"), kAirframes);
  EXPECT_TRUE(!p.single && p.pairs);
}

TEST(CampaignFile, BadKeysAndValuesNameTheFileLineAndField) {
  const Scratch s;
  auto error = [&](const std::string& text) {
    const std::string path = s.write("bad.yaml", text);
    return error_of([&] { load_campaign_file(path, kAirframes); }).substr(path.size());
  };
  const std::string base = "airframes: [tilt-hex]\n";
  EXPECT_EQ(error(base + "colour: red\n"),
            ":2: field 'colour': unknown key (allowed here: name, airframes, losses, seeds, wiring, time_mode, duration_s, "
            "fault_at_s, parallel, stop_opposite, controller)");
  EXPECT_EQ(error("losses: single\n"), ":1: field 'airframes': missing (required)");
  EXPECT_EQ(error("airframes: [[1]]\n"), ":1: field 'airframes[0]': expected an airframe name or path");
  EXPECT_EQ(error(base + "losses: triple\n"), ":2: field 'losses': expected single, pairs or both, got 'triple'");
  EXPECT_EQ(error(base + "seeds: [1, -2]\n"), ":2: field 'seeds': seeds are whole numbers >= 0, got -2");
  EXPECT_EQ(error(base + "parallel: 65\n"), ":2: field 'parallel': must be a whole number 1-64, got 65");
  EXPECT_EQ(error(base + "stop_opposite: x\n"), ":2: field 'stop_opposite': expected auto, always or never, got 'x'");
  // The default failure time (2 s) must lie within a shorter duration too.
  EXPECT_EQ(error(base + "duration_s: 1\n"), ":1: field 'fault_at_s': must be within [0, duration_s), got 2");
  EXPECT_EQ(error(base + "duration_s: 20\nfault_at_s: 20\n"), ":3: field 'fault_at_s': must be within [0, duration_s), got 20");
}
