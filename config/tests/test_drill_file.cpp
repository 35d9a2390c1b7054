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

// Every member but `source` (where the file was read from).
void expect_same_drill(const DrillFile& a, const DrillFile& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.airframe, b.airframe);
  EXPECT_EQ(a.wiring, b.wiring);
  EXPECT_EQ(a.time_mode, b.time_mode);
  EXPECT_EQ(a.duration_s, b.duration_s);  // exactly: a double written is the double read
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.start_W_m, b.start_W_m);
  EXPECT_EQ(a.reference_W_m, b.reference_W_m);
  EXPECT_EQ(a.reference_rpy_deg, b.reference_rpy_deg);
  EXPECT_EQ(a.ideal_sensor, b.ideal_sensor);
  EXPECT_EQ(a.ideal_motors, b.ideal_motors);
  EXPECT_EQ(a.stop_opposite, b.stop_opposite);
  EXPECT_EQ(a.hold_position_on_failure, b.hold_position_on_failure);
  ASSERT_EQ(a.faults.size(), b.faults.size());
  for (std::size_t i = 0; i < a.faults.size(); ++i) {
    EXPECT_EQ(a.faults[i].t_s, b.faults[i].t_s) << i;
    EXPECT_EQ(a.faults[i].kind, b.faults[i].kind) << i;
    EXPECT_EQ(a.faults[i].rotors, b.faults[i].rotors) << i;
    EXPECT_EQ(a.faults[i].node, b.faults[i].node) << i;
    EXPECT_EQ(a.faults[i].value, b.faults[i].value) << i;
    EXPECT_EQ(a.faults[i].duration_s, b.faults[i].duration_s) << i;
  }
  EXPECT_EQ(a.controller.command, b.controller.command);
  EXPECT_EQ(a.controller.version, b.controller.version);
}

Fault fault_at(double t_s, FaultKind kind, std::vector<int> rotors, std::string node, double value, double duration_s) {
  Fault f;
  f.t_s = t_s;
  f.kind = kind;
  f.rotors = std::move(rotors);
  f.node = std::move(node);
  f.value = value;
  f.duration_s = duration_s;
  return f;
}

// A drill with every member away from its default: numbers that 6 or 15 digits would not
// carry, a text YAML would take for something else, faults of each shape of kFaultKinds
// (rotors, rotors and a value, a node with a duration, a value with a duration).
DrillFile every_member_set(const std::string& controller) {
  DrillFile d;
  d.name = "round: trip";
  d.description = "not a number: 1.5, # not a comment";
  d.airframe = kAirframes + "/y-hex.yaml";
  d.wiring = Wiring::kHil;
  d.time_mode = TimeMode::kRealtime;
  d.duration_s = 12.345678901234567;
  d.seed = 4294967297;
  d.start_W_m = Eigen::Vector3d(0.1, -2.5, 1.2345678);
  d.reference_W_m = Eigen::Vector3d(1.0 / 3.0, 2, 3e-9);
  d.reference_rpy_deg = Eigen::Vector3d(0, 10, 2.0 / 3.0);
  d.ideal_sensor = true;
  d.ideal_motors = true;
  d.stop_opposite = core::StopOpposite::kNever;
  d.hold_position_on_failure = false;  // given, though false
  d.faults = {fault_at(0.1, FaultKind::kRotorFail, {0}, "", 0, 0),
              fault_at(1.2345678, FaultKind::kRotorDegrade, {1, 4}, "", 0.1, 0),
              fault_at(2.5, FaultKind::kSensorDelay, {}, "", 0.0123456789, 2.0 / 3.0),
              fault_at(3, FaultKind::kProcessKill, {}, "esc2", 0, 0.7),
              fault_at(4, FaultKind::kProcessFreeze, {}, "controller", 0, 1.5),
              fault_at(5, FaultKind::kCanLoss, {}, "", 0.25, 0)};
  d.controller.command = controller;
  d.controller.version = "1.0";  // a text, though it looks like a number
  return d;
}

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

TEST(DrillFile, ADrillWrittenIsReadBackAsTheSameDrill) {
  const Scratch s;
  const std::string ctl = s.write("my ctl", "#!/bin/sh\nexit 0\n");
  fs::permissions(ctl, fs::perms::owner_all);
  // As read_controller keeps it: the program absolute, each word POSIX-quoted when it must be.
  const DrillFile all = every_member_set("'" + ctl + "' --gains 'a b, c: d' {run_dir}/g.txt");
  const std::string path = (s.dir / "all.yaml").string();
  save_drill_file(all, path, "every member");
  const DrillFile back = load_drill_file(path, kAirframes);
  expect_same_drill(back, all);
  EXPECT_EQ(back.source, path);

  DrillFile fewer = all;  // no version, no failsafe, no faults, defaults elsewhere
  fewer.controller.version.clear();
  fewer.stop_opposite.reset();
  fewer.hold_position_on_failure.reset();
  fewer.faults.clear();
  fewer.description.clear();
  fewer.ideal_sensor = fewer.ideal_motors = false;
  fewer.reference_W_m = fewer.start_W_m;
  save_drill_file(fewer, path, "fewer");
  expect_same_drill(load_drill_file(path, kAirframes), fewer);

  DrillFile ours = fewer;  // hil-controller, one failsafe member
  ours.controller = {};
  ours.hold_position_on_failure = true;
  save_drill_file(ours, path, "ours");
  expect_same_drill(load_drill_file(path, kAirframes), ours);
}

TEST(DrillFile, EveryShippedDrillWrittenIsReadBackAsTheSameDrill) {
  const Scratch s;
  int n = 0;
  for (const auto& e : fs::directory_iterator(std::string(HIL_SOURCE_DIR) + "/drills")) {
    const DrillFile shipped = load_drill_file(e.path().string(), kAirframes);
    const std::string path = (s.dir / e.path().filename()).string();
    save_drill_file(shipped, path, "a copy of " + e.path().string());
    SCOPED_TRACE(e.path().string());
    expect_same_drill(load_drill_file(path, kAirframes), shipped);
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST(DrillFile, AWrittenDrillLeavesOutWhatTheFileMayLeaveOut) {
  const Scratch s;
  const std::string ctl = s.write("ctl", "#!/bin/sh\nexit 0\n");
  fs::permissions(ctl, fs::perms::owner_all);
  DrillFile d;  // as a campaign writes its drills
  d.name = "tilt-hex-r1-r4-s3";
  d.airframe = kAirframes + "/tilt-hex.yaml";
  d.wiring = Wiring::kSil;
  d.duration_s = 8;
  d.seed = 3;
  d.faults = {fault_at(1.2345678, FaultKind::kRotorFail, {0, 3}, "", 0, 0)};
  d.controller.command = ctl;
  const std::string path = (s.dir / "campaign-drill.yaml").string();
  save_drill_file(d, path, "generated by a test\nin two lines");
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // No description, reference_W_m (the start), ideal_* (false), failsafe (none given): the
  // file's defaults. 1.2345678 as written by hand, not 1.23457 (6 digits).
  EXPECT_EQ(text, "# generated by a test\n# in two lines\n"
                  "name: tilt-hex-r1-r4-s3\nairframe: " + kAirframes + "/tilt-hex.yaml\nwiring: sil\ntime_mode: lockstep\n"
                  "duration_s: 8\nseed: 3\nstart_W_m: [0, 0, 1]\nreference_rpy_deg: [0, 0, 0]\n"
                  "faults:\n  - {at_s: 1.2345678, kind: rotor_fail, rotors: [1, 4]}\ncontroller: " + ctl + "\n");
  EXPECT_EQ(load_drill_file(path, kAirframes).faults.at(0).t_s, 1.2345678);

  d.stop_opposite = core::StopOpposite::kAlways;  // a member given: the section, that member alone
  d.reference_W_m = Eigen::Vector3d(0, 0, 2);
  d.controller.version = "v2";
  save_drill_file(d, path, "again");
  std::ifstream again(path);
  const std::string text2((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_NE(text2.find("\nreference_W_m: [0, 0, 2]\n"), std::string::npos) << text2;
  EXPECT_NE(text2.find("\nfailsafe:\n  stop_opposite: always\nfaults:"), std::string::npos) << text2;
  EXPECT_NE(text2.find("\ncontroller: {command: " + ctl + ", version: v2}\n"), std::string::npos) << text2;
}

TEST(DrillFile, ADrillThatCannotBeWrittenNamesThePath) {
  const DrillFile d;
  const std::string path = "/nonexistent-directory/d.yaml";
  EXPECT_EQ(error_of([&] { save_drill_file(d, path, "x"); }), path + ": cannot write the drill file");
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
