// Whether a real-time run held real time, from the nodes' stats as they write them (the
// figures are made up here; the rule is README "Real time").
#include <gtest/gtest.h>

#include "hil/postrun/run_summary.hpp"

using hil::postrun::realtime_verdict;

namespace {

hil::config::RunConfig realtime_run(hil::config::Wiring wiring) {
  hil::config::RunConfig rc;
  rc.time_mode = hil::config::TimeMode::kRealtime;
  rc.wiring = wiring;
  return rc;  // 500 Hz control: 1 s is 500 ticks
}

const nlohmann::json kPlantOnTime = {{"deadline_misses", 3}, {"max_late_ms", 1.2}, {"late_commands", 0}};
const nlohmann::json kNone = nlohmann::json::object();  // a stats file not there

}  // namespace

// The vcan sandbox's CAN segment behind real time: the host's plant kept its ticks, but the
// bridge superseded 358 of 500 commands (a 1 s hover measured here: 31 % of 1155 over its life).
TEST(RealtimeVerdict, ABridgeThatSupersededMoreThanFivePercentOfTheCommandsDidNotHoldRealTime) {
  const auto rc = realtime_run(hil::config::Wiring::kHil);
  const nlohmann::json behind = realtime_verdict(rc, kPlantOnTime, kNone, {{"superseded_commands", 358}}, 1.0);
  EXPECT_FALSE(behind["held"].get<bool>());
  EXPECT_EQ(behind["why"], "358 of 500 rotor commands superseded in the CAN bridge before they reached the bus (71.6 %, "
                           "tolerance 5 %)");
  EXPECT_EQ(behind["superseded_commands"], 358.0);
  EXPECT_TRUE(realtime_verdict(rc, kPlantOnTime, kNone, {{"superseded_commands", 25}}, 1.0)["held"].get<bool>());  // 5 %
  EXPECT_FALSE(realtime_verdict(rc, kPlantOnTime, kNone, {{"superseded_commands", 26}}, 1.0)["held"].get<bool>());
}

TEST(RealtimeVerdict, SilHasNoBridge) {
  const nlohmann::json sil = realtime_verdict(realtime_run(hil::config::Wiring::kSil), kPlantOnTime, kNone, kNone, 1.0);
  EXPECT_TRUE(sil["held"].get<bool>()) << sil.dump();
  EXPECT_FALSE(sil.contains("superseded_commands"));
}

TEST(RealtimeVerdict, LatePlantTicksComeFirst) {
  const nlohmann::json late = {{"deadline_misses", 40}, {"max_late_ms", 3.0}, {"late_commands", 0}};
  const nlohmann::json r =
      realtime_verdict(realtime_run(hil::config::Wiring::kHil), late, kNone, {{"superseded_commands", 300}}, 1.0);
  EXPECT_EQ(r["why"].get<std::string>().rfind("40 of 500 plant ticks late (8.0 %", 0), 0u) << r["why"];
}
