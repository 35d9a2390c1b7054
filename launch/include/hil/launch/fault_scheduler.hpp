// The drill's process faults (kill and restart, freeze and resume) and the babbling CAN node:
// which process actions are due, from the schedule, the plant's simulated time and the wall
// time. Pure: the session carries the actions out. The other faults (rotor, sensor, CAN link)
// are carried out by the nodes themselves; here they are passed over.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::launch {

enum class ActionKind {
  kKill,         // SIGKILL the node
  kFreeze,       // SIGSTOP the node
  kResume,       // SIGCONT the frozen node
  kRestart,      // start the killed node again
  kBabbleStart,  // start the babbling node (cangen on the bus)
  kBabbleStop,   // stop it
};

struct ProcessAction {
  ActionKind kind = ActionKind::kKill;
  std::string node;  // empty for the babbling node
  std::string note;  // what the run records, e.g. "process_kill controller, restart in 0.2 s of wall time"
};

// In lockstep the plant's clock stops while the controller or the bridge is down (it waits
// for them), so their outage is timed in wall seconds. Without an ESC or the ground station
// the vehicle flies on, so theirs is simulated time, like every other fault's.
bool stops_the_clock(const std::string& node);

class FaultScheduler {
 public:
  // `faults` in time order (as the drill loader sorts them); `nodes` the processes the run
  // started (faults of any other are passed over); `babble_iface` the CAN interface a
  // babbling node floods, empty without a bus (SIL: babble faults are passed over).
  FaultScheduler(std::vector<config::Fault> faults, std::set<std::string> nodes, std::string babble_iface);

  // The actions due at simulated time `sim_s` and wall time `wall_s` (seconds on a monotonic
  // clock, from any origin), in the order to carry them out: the faults whose time has come,
  // then the restarts and resumes that are due, then the end of the babble. Call it
  // repeatedly with non-decreasing times; each action is returned once.
  std::vector<ProcessAction> due(double sim_s, double wall_s);

  // Killed or frozen on purpose and not back yet: its end is not a failure of the run.
  bool down(const std::string& node) const;
  // Frozen nodes whose resume is still pending: to resume before stopping them.
  std::vector<std::string> still_frozen() const;

 private:
  // A restart or resume, due at a simulated or a wall time.
  struct Pending {
    bool wall_clock = false;  // due_s is wall time (the node stops the clock), else simulated
    double due_s = 0.0;
    std::string node;
    bool resume = false;  // SIGCONT (freeze) rather than restart (kill)
  };

  void start_fault(const config::Fault& f, double wall_s, std::vector<ProcessAction>& out);
  void end_outages(double sim_s, double wall_s, std::vector<ProcessAction>& out);

  std::vector<config::Fault> faults_;
  std::set<std::string> nodes_;
  std::string babble_iface_;
  std::size_t next_fault_ = 0;
  std::vector<Pending> pending_;
  std::set<std::string> down_;
  bool babbling_ = false;
  double babble_until_sim_s_ = 0.0;
};

}  // namespace hil::launch
