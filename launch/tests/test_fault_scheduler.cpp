// The drill's process-fault schedule, without processes: which actions are due when.
#include <gtest/gtest.h>

#include "hil/launch/fault_scheduler.hpp"

using namespace hil;
using launch::ActionKind;
using launch::FaultScheduler;
using launch::ProcessAction;

namespace {

config::Fault process_fault(config::FaultKind kind, const std::string& node, double t_s, double duration_s) {
  config::Fault f;
  f.kind = kind;
  f.node = node;
  f.t_s = t_s;
  f.duration_s = duration_s;
  return f;
}

const std::set<std::string> kHilNodes = {"ground_station", "esc1", "esc2", "can_bridge", "controller"};

std::vector<ActionKind> kinds(const std::vector<ProcessAction>& actions) {
  std::vector<ActionKind> out;
  for (const auto& a : actions) out.push_back(a.kind);
  return out;
}

}  // namespace

TEST(FaultScheduler, NothingBeforeTheFaultTime) {
  FaultScheduler s({process_fault(config::FaultKind::kProcessKill, "esc1", 5.0, 1.0)}, kHilNodes, "vcan0");
  EXPECT_TRUE(s.due(0.0, 0.0).empty());
  EXPECT_TRUE(s.due(4.999, 100.0).empty());
  EXPECT_FALSE(s.down("esc1"));
}

TEST(FaultScheduler, ControllerKilledForWallTimeRestartsAfterThatWallTime) {
  // The plant's clock stops without the controller: its outage is wall time.
  FaultScheduler s({process_fault(config::FaultKind::kProcessKill, "controller", 5.0, 0.2)}, kHilNodes, "vcan0");
  const auto kill = s.due(5.0, 10.0);
  ASSERT_EQ(kill.size(), 1u);
  EXPECT_EQ(kill[0].kind, ActionKind::kKill);
  EXPECT_EQ(kill[0].node, "controller");
  EXPECT_EQ(kill[0].note, "process_kill controller, restart in 0.2 s of wall time");
  EXPECT_TRUE(s.down("controller"));
  // Simulated time stands still (or even advances): only wall time counts.
  EXPECT_TRUE(s.due(5.0, 10.19).empty());
  EXPECT_TRUE(s.due(50.0, 10.19).empty());
  const auto restart = s.due(5.0, 10.2);
  ASSERT_EQ(restart.size(), 1u);
  EXPECT_EQ(restart[0].kind, ActionKind::kRestart);
  EXPECT_EQ(restart[0].note, "restart controller");
  EXPECT_FALSE(s.down("controller"));
  EXPECT_TRUE(s.due(100.0, 100.0).empty());  // each action once
}

TEST(FaultScheduler, EscKilledForOneSecondRestartsOneSimulatedSecondAfterTheFault) {
  // Without an ESC the vehicle flies on: its outage is simulated time, from the fault's time.
  FaultScheduler s({process_fault(config::FaultKind::kProcessKill, "esc2", 5.0, 1.0)}, kHilNodes, "vcan0");
  const auto kill = s.due(5.02, 0.0);  // carried out at the first progress line past 5 s
  ASSERT_EQ(kinds(kill), std::vector<ActionKind>{ActionKind::kKill});
  EXPECT_EQ(kill[0].note, "process_kill esc2, restart in 1 s");
  EXPECT_TRUE(s.due(5.99, 1000.0).empty());  // wall time does not count
  const auto restart = s.due(6.0, 1000.0);
  ASSERT_EQ(kinds(restart), std::vector<ActionKind>{ActionKind::kRestart});
  EXPECT_EQ(restart[0].node, "esc2");
}

TEST(FaultScheduler, KillWithoutDurationIsNeverRestarted) {
  FaultScheduler s({process_fault(config::FaultKind::kProcessKill, "ground_station", 2.0, 0.0)}, kHilNodes, "vcan0");
  const auto kill = s.due(2.0, 0.0);
  ASSERT_EQ(kill.size(), 1u);
  EXPECT_EQ(kill[0].note, "process_kill ground_station");
  EXPECT_TRUE(s.due(1e6, 1e6).empty());
  EXPECT_TRUE(s.down("ground_station"));  // its end is not a failure of the run
}

TEST(FaultScheduler, FreezeThenResume) {
  FaultScheduler s({process_fault(config::FaultKind::kProcessFreeze, "ground_station", 3.0, 0.5)}, kHilNodes, "vcan0");
  const auto freeze = s.due(3.0, 0.0);
  ASSERT_EQ(kinds(freeze), std::vector<ActionKind>{ActionKind::kFreeze});
  EXPECT_EQ(freeze[0].note, "process_freeze ground_station for 0.5 s");
  EXPECT_EQ(s.still_frozen(), std::vector<std::string>{"ground_station"});
  EXPECT_TRUE(s.due(3.49, 0.0).empty());
  const auto resume = s.due(3.5, 0.0);
  ASSERT_EQ(kinds(resume), std::vector<ActionKind>{ActionKind::kResume});
  EXPECT_EQ(resume[0].note, "resume ground_station");
  EXPECT_TRUE(s.still_frozen().empty());
  EXPECT_FALSE(s.down("ground_station"));
}

TEST(FaultScheduler, ControllerFrozenForWallTime) {
  FaultScheduler s({process_fault(config::FaultKind::kProcessFreeze, "controller", 3.0, 0.2)}, kHilNodes, "");
  EXPECT_EQ(s.due(3.0, 7.0)[0].note, "process_freeze controller for 0.2 s of wall time");
  EXPECT_TRUE(s.due(3.0, 7.1).empty());
  EXPECT_EQ(kinds(s.due(3.0, 7.2)), std::vector<ActionKind>{ActionKind::kResume});
}

TEST(FaultScheduler, BabbleWindow) {
  config::Fault babble;
  babble.kind = config::FaultKind::kCanBabble;
  babble.t_s = 4.0;
  babble.duration_s = 2.0;
  FaultScheduler s({babble}, kHilNodes, "vcan0");
  EXPECT_TRUE(s.due(3.9, 0.0).empty());
  const auto start = s.due(4.0, 0.0);
  ASSERT_EQ(kinds(start), std::vector<ActionKind>{ActionKind::kBabbleStart});
  EXPECT_EQ(start[0].note, "can_babble: cangen flooding vcan0");
  EXPECT_TRUE(s.due(5.99, 0.0).empty());
  const auto stop = s.due(6.0, 0.0);
  ASSERT_EQ(kinds(stop), std::vector<ActionKind>{ActionKind::kBabbleStop});
  EXPECT_EQ(stop[0].note, "can_babble ends");
  EXPECT_TRUE(s.due(100.0, 0.0).empty());
}

TEST(FaultScheduler, BabbleWithoutDurationLastsTheRun) {
  config::Fault babble;
  babble.kind = config::FaultKind::kCanBabble;
  babble.t_s = 1.0;
  FaultScheduler s({babble}, kHilNodes, "vcan0");
  EXPECT_EQ(s.due(1.0, 0.0).size(), 1u);
  EXPECT_TRUE(s.due(1e9, 1e9).empty());
}

TEST(FaultScheduler, PassesOverWhatTheNodesCarryOutAndNodesNotRunning) {
  config::Fault rotor;
  rotor.kind = config::FaultKind::kRotorFail;
  rotor.t_s = 1.0;
  rotor.rotors = {0};
  config::Fault babble;
  babble.kind = config::FaultKind::kCanBabble;
  babble.t_s = 1.5;
  // SIL: no bridge, no ESCs, no bus; a run without ground station.
  FaultScheduler s({rotor, babble, process_fault(config::FaultKind::kProcessKill, "ground_station", 2.0, 1.0),
                    process_fault(config::FaultKind::kProcessKill, "controller", 3.0, 0.2)},
                   {"controller"}, "");
  const auto actions = s.due(3.0, 0.0);
  ASSERT_EQ(actions.size(), 1u);
  EXPECT_EQ(actions[0].node, "controller");
  EXPECT_FALSE(s.down("ground_station"));
}

TEST(FaultScheduler, FaultsDueTogetherInScheduleOrderThenTheirEnds) {
  // A late progress line: the kill, the freeze and the freeze's (simulated) end all at once.
  FaultScheduler s({process_fault(config::FaultKind::kProcessKill, "controller", 1.0, 0.2),
                    process_fault(config::FaultKind::kProcessFreeze, "esc1", 1.5, 0.1)},
                   kHilNodes, "vcan0");
  EXPECT_EQ(kinds(s.due(2.0, 0.0)), (std::vector<ActionKind>{ActionKind::kKill, ActionKind::kFreeze, ActionKind::kResume}));
  EXPECT_EQ(kinds(s.due(2.0, 0.2)), std::vector<ActionKind>{ActionKind::kRestart});
}
