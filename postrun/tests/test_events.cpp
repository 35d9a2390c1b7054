// The report's event list folds repeats (issue 11: "controller matched the plant" 20 times).
#include "hil/postrun/events.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace hil::postrun;

namespace {
RunEvent ev(double t, const std::string& node, const std::string& kind, const std::string& text) {
  return RunEvent{t, node, kind, text, 0, 1};
}
}  // namespace

// A HIL start-up as recorded: three nodes repeat "ready" every 100 ms, interleaved, until the
// plant starts; then the plant's "start" and the run's own events.
TEST(ReportEvents, RepeatedReadyEventsAreListedOnceWithTheirCount) {
  std::vector<RunEvent> log;
  for (int k = 0; k < 20; ++k) {
    log.push_back(ev(0.0, "controller", "ready", "controller matched the plant"));
    if (k < 12) log.push_back(ev(0.0, "can_bridge", "ready", "can bridge matched and every ESC answered"));
    if (k < 3) log.push_back(ev(0.0, "ground_station", "ready", "ground station matched every writer"));
  }
  log.push_back(ev(0.0, "plant", "start", "lockstep"));
  log.push_back(ev(5.012, "controller", "loss_detected", "rotor 1: ESC failure flag"));
  log.push_back(ev(5.012, "controller", "switched_to_failed", "rotors 1,4 stopped"));

  const std::vector<RunEvent> folded = fold_repeated_events(log);
  ASSERT_EQ(folded.size(), 6u);
  EXPECT_EQ(folded[0].node, "controller");
  EXPECT_EQ(folded[0].count, 20);
  EXPECT_EQ(folded[1].node, "can_bridge");
  EXPECT_EQ(folded[1].count, 12);
  EXPECT_EQ(folded[2].node, "ground_station");
  EXPECT_EQ(folded[2].count, 3);
  EXPECT_EQ(folded[3].kind, "start");
  EXPECT_EQ(folded[4].kind, "loss_detected");
  EXPECT_EQ(folded[5].kind, "switched_to_failed");
  for (std::size_t i = 3; i < folded.size(); ++i) EXPECT_EQ(folded[i].count, 1);
  EXPECT_EQ(event_line(folded[0]), "    0.000 s  controller  ready: controller matched the plant (x20)");
  EXPECT_EQ(event_line(folded[4]), "    5.012 s  controller  loss_detected: rotor 1: ESC failure flag");
}

// Only identical events at the same simulated time fold: the same text later, from another
// node, or of another kind stays a line of its own.
TEST(ReportEvents, EventsThatDifferInAnyFieldAreKept) {
  const std::vector<RunEvent> log = {
      ev(5.0, "controller", "loss_detected", "rotor 1"), ev(7.0, "controller", "loss_detected", "rotor 1"),
      ev(5.0, "plant", "loss_detected", "rotor 1"),      ev(5.0, "controller", "note", "rotor 1"),
      ev(5.0, "controller", "loss_detected", "rotor 2"), ev(5.0, "controller", "loss_detected", "rotor 1")};
  const std::vector<RunEvent> folded = fold_repeated_events(log);
  ASSERT_EQ(folded.size(), 5u);
  EXPECT_EQ(folded[0].count, 2);  // the first and the last
  EXPECT_EQ(folded[1].t_s, 7.0);
  for (std::size_t i = 1; i < folded.size(); ++i) EXPECT_EQ(folded[i].count, 1);
  EXPECT_TRUE(fold_repeated_events({}).empty());
}
