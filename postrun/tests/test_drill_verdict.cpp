// The drill's recovery and verdict from given figures, without a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hil/postrun/drill_report.hpp"

using namespace hil::postrun;

namespace {

// A vehicle state every 10 ms from 0 to `end_s`; position error `e_p(t)`, angular rate 0.
struct States {
  std::vector<double> t, e_p, rate;
};

template <typename F>
States states(double end_s, F e_p) {
  States s;
  for (int k = 0; k * 0.01 <= end_s + 1e-9; ++k) {
    s.t.push_back(k * 0.01);
    s.e_p.push_back(e_p(k * 0.01));
    s.rate.push_back(0.0);
  }
  return s;
}

DrillOutcome airborne(double final_error_m) {
  DrillOutcome o;
  o.final_position_error_m = final_error_m;
  o.fault_s = 5.0;
  return o;
}

}  // namespace

TEST(FindRecovery, PeakAfterTheFaultAndTheStartOfTheFinalHover) {
  // Off by 0.5 m before the fault (not counted), 0.3 m peak at 6 s, back within 0.1 m from 7 s.
  const States s = states(12.0, [](double t) { return t < 5.0 ? 0.5 : t < 6.0 ? 0.3 * (t - 5.0) : t < 7.0 ? 0.3 : 0.01; });
  const Recovery r = find_recovery(s.t, s.e_p, s.rate, 5.0);
  EXPECT_NEAR(r.peak_position_error_m, 0.3, 1e-9);
  EXPECT_NEAR(r.peak_at_s, 6.0, 1e-9);
  EXPECT_NEAR(r.recovered_at_s, 7.0, 1e-9);
}

TEST(FindRecovery, HoverHeldLessThanTwoSecondsIsNoRecovery) {
  const States s = states(8.5, [](double t) { return t < 7.0 ? 0.3 : 0.01; });
  EXPECT_TRUE(std::isnan(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s));
}

TEST(FindRecovery, LeavingTheHoverAgainUndoesTheRecovery) {
  const States s = states(12.0, [](double t) { return t > 6.0 && t < 9.0 ? 0.01 : 0.3; });
  EXPECT_TRUE(std::isnan(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s));
}

TEST(FindRecovery, SpinningIsNotHovering) {
  States s = states(12.0, [](double) { return 0.0; });
  for (double& w : s.rate) w = kRecoveredAngularRateRadps;
  EXPECT_TRUE(std::isnan(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s));
}

// States every 2 ms, as the plant publishes them (500 Hz): the position error settled at
// 0.02 m from 6 s, the angular rate at 0.02 rad/s from 6 s (0.3 before), and `blip` added to
// the rate from blip_at_s for blip_s.
States hover_with_rate_blip(double blip_at_s, double blip_s, double blip_radps) {
  States s;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * 0.002;
    s.t.push_back(t);
    s.e_p.push_back(t < 6.0 ? 0.2 : 0.02);
    const bool in_blip = t >= blip_at_s - 1e-9 && t < blip_at_s + blip_s - 1e-9;
    s.rate.push_back((t < 6.0 ? 0.3 : 0.02) + (in_blip ? blip_radps : 0.0));
  }
  return s;
}

// The HIL Tilt-Hex of issue 33: one 6 ms |omega| blip just above 0.05 rad/s, 1.5 s into the
// hold. On the states themselves it restarts the 2 s (recovery at 7.506 s, not 6 s); on the
// 50 ms medians it does not.
TEST(FindRecovery, AShortBlipJustOverTheRateBoundDoesNotRestartTheHold) {
  const States s = hover_with_rate_blip(7.5, 0.006, 0.0301);
  ASSERT_EQ(std::count_if(s.rate.begin(), s.rate.end(), [&](double w) { return w > 0.05 && w < 0.1; }), 3);
  EXPECT_NEAR(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s, 6.0, 1e-9);
  // However high a blip is: 22 ms is under half the median's window (up to 12 states of 2 ms).
  EXPECT_NEAR(find_recovery(s.t, s.e_p, hover_with_rate_blip(7.5, 0.022, 5.0).rate, 5.0).recovered_at_s, 6.0, 1e-9);
}

// What lasts longer than half the window is no blip: the hold restarts after it, within a
// few states of its end (the median's half width, 25 ms).
TEST(FindRecovery, AnExcursionLongerThanHalfTheMedianWindowRestartsTheHold) {
  for (const double len_s : {0.03, 0.1, 1.0}) {
    const States s = hover_with_rate_blip(7.5, len_s, 0.0301);
    const double at = find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s;
    EXPECT_GT(at, 7.5) << len_s << " s";
    EXPECT_NEAR(at, 7.5 + len_s, kRecoveredMedianS / 2 + 1e-9) << len_s << " s";
  }
  // ... and the same on the position error.
  States s = hover_with_rate_blip(0, 0, 0);
  for (std::size_t k = 0; k < s.t.size(); ++k) s.e_p[k] += s.t[k] >= 8.0 && s.t[k] < 8.2 ? 0.1 : 0.0;
  EXPECT_NEAR(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s, 8.2, kRecoveredMedianS / 2 + 1e-9);
}

// A rate over the bound with single states below it is not hovering either.
TEST(FindRecovery, ShortDipsUnderTheBoundAreNoHover) {
  States s = hover_with_rate_blip(0, 0, 0);
  for (std::size_t k = 0; k < s.t.size(); ++k) s.rate[k] = k % 5 == 0 ? 0.0 : 0.06;
  EXPECT_TRUE(std::isnan(find_recovery(s.t, s.e_p, s.rate, 5.0).recovered_at_s));
}

TEST(DrillVerdict, Recovered) {
  DrillOutcome o = airborne(0.02);
  o.recovered_at_s = 6.234;
  const Verdict v = drill_verdict(o);
  EXPECT_EQ(v.verdict, "recovered");
  EXPECT_EQ(v.why, "static hover within 1.23 s");
}

TEST(DrillVerdict, DegradedWhenAirborneButNotSettled) {
  const Verdict v = drill_verdict(airborne(0.25));
  EXPECT_EQ(v.verdict, "degraded");
  EXPECT_EQ(v.why, "airborne, but static hover not held for 2 s (final error 0.250 m)");
}

TEST(DrillVerdict, LostOnTheGroundFarAwayOrWithoutStaticHover) {
  DrillOutcome ground = airborne(0.02);
  ground.on_ground = true;
  ground.recovered_at_s = 6.0;
  EXPECT_EQ(drill_verdict(ground).verdict, "lost");
  EXPECT_EQ(drill_verdict(ground).why, "on the ground");
  EXPECT_EQ(drill_verdict(airborne(1.5)).why, "position error 1.50 m");
  DrillOutcome no_hover = airborne(0.02);
  no_hover.no_static_hover = true;
  no_hover.recovered_at_s = 6.0;
  EXPECT_EQ(drill_verdict(no_hover).verdict, "lost");
  EXPECT_EQ(drill_verdict(no_hover).why, "the remaining rotors cannot hover statically");
}

TEST(DrillVerdict, LostWhenTheRunEndedWithTheNodeThatEndedIt) {
  DrillOutcome o = airborne(0.02);
  o.recovered_at_s = 6.0;
  o.exit_reason = "controller exited with status 3";
  o.stopped_because = " (controller: plant silent for 2 s)";
  const Verdict v = drill_verdict(o);
  EXPECT_EQ(v.verdict, "lost");
  EXPECT_EQ(v.why, "run ended: controller exited with status 3 (controller: plant silent for 2 s)");
}

TEST(DrillVerdict, NoVehicleStateIsLost) {
  DrillOutcome o;
  o.flew = false;
  EXPECT_EQ(drill_verdict(o).verdict, "lost");
}

// Detection is the controller's own word (docs/controller.md "Grading"), never guessed.
TEST(ControllerDetection, TheFirstStatusThatMarksARotorFailedAtOrAfterTheFault) {
  // Status every 2 ms from 0 to 10 s; rotor 1 marked failed from 5.006 s (and, before the
  // fault, a spurious mark at 1 s that does not count).
  std::vector<StatusSample> status;
  for (int k = 0; k <= 5000; ++k) {
    const double t = 0.002 * k;
    status.push_back({t, (k == 500 || k >= 2503) ? 1u : 0u});
  }
  const DetectionReport d = controller_detection(status, std::nan(""), 5.0);
  EXPECT_EQ(d.source, "controller_status");
  EXPECT_NEAR(d.t_s, 5.006, 1e-12);
  // A status stream whose mask stays 0 is "not detected", whatever events say.
  for (StatusSample& s : status) s.failed_mask = 0;
  const DetectionReport none = controller_detection(status, 5.01, 5.0);
  EXPECT_EQ(none.source, "controller_status");
  EXPECT_TRUE(std::isnan(none.t_s));
}

TEST(ControllerDetection, WithoutAStatusTheLossEventElseNotReported) {
  const DetectionReport by_event = controller_detection({}, 5.004, 5.0);
  EXPECT_EQ(by_event.source, "run_event");
  EXPECT_DOUBLE_EQ(by_event.t_s, 5.004);
  const DetectionReport nothing = controller_detection({}, std::nan(""), 5.0);
  EXPECT_EQ(nothing.source, "not reported");
  EXPECT_TRUE(std::isnan(nothing.t_s));
}

TEST(DrillVerdict, AnIntruderLosesTheDrillWhateverTheFlight) {
  DrillOutcome o = airborne(0.01);
  o.recovered_at_s = 6.0;
  EXPECT_EQ(drill_verdict(o).verdict, "recovered");
  o.intruder = "ground_station: hil/vehicle_state (owner: plant): a writer of participant 'controller'";
  const Verdict v = drill_verdict(o);
  EXPECT_EQ(v.verdict, "lost");
  EXPECT_EQ(v.why, "a topic written by a participant that does not own it: " + o.intruder);
}
