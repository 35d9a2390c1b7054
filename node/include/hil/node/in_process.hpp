// The nodes of a lockstep run in one process: each on its own Ports of one MemoryBus, taken
// through the lifecycle run_node gives a node process (ready, running, ended; the node-state
// samples, RUN/<node>_stats.json) and stepped in turn on a simulated clock. No DDS, no
// processes, no wake-ups: a tick costs what the nodes' own work costs.
//
// A round steps every node that is not done once, in the order added; a node whose step
// asks for no wait is stepped again at once (the plant finishes tick k and starts k+1 in one
// turn). A round that wrote something moves the clock by 1 us; a round that wrote nothing
// jumps it to the earliest wake-up asked for, so a peer timeout costs no wall time and the
// run is deterministic whatever the machine's load.
#pragma once

#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "hil/node/node.hpp"

namespace hil::node {

class InProcessRun {
 public:
  // `start`: the simulated clock's origin (any: nodes use differences only).
  InProcessRun(MemoryBus& bus, std::string run_dir, Clock::time_point start = Clock::time_point{} + 1h);
  // The node, its ports on the run's bus and its lifecycle. `ends_with_plant`: a follower
  // (controller) ends when the plant has ended; false: a recorder, ended after all others.
  void add(Node& node, Ports& ports, Lifecycle& lifecycle, NodeName as, bool ends_with_plant, std::ostream& log);
  Clock::time_point now() const { return now_; }
  // The node clock (for a node that reads its own: the plant).
  std::function<Clock::time_point()> clock() const {
    return [this] { return now_; };
  }

  struct Result {
    bool ready = false;          // every node became ready (else nothing ran)
    std::string not_ready;       // the first node that did not, and why
    std::vector<int> exit_codes;  // per node, in the order added
  };
  // Runs until every node has ended, `stop` is set, or `limit` of simulated clock passed
  // (then every node is ended as on a stop). `on_round` after each round (progress).
  Result run(const std::atomic<bool>& stop, Clock::duration limit, const std::function<void()>& on_round = {});

 private:
  struct Member {
    Node* node;
    Ports* ports;
    Lifecycle* lifecycle;
    NodeName as;
    bool ends_with_plant;
    std::ostream* log;
    bool running = false, ended = false;
    int exit_code = 0;
  };
  bool await_ready(Result& r, Clock::duration timeout);
  void finish(Member& m, bool stopped);
  bool plant_ended() const;

  MemoryBus& bus_;
  std::string run_dir_;
  Clock::time_point now_;
  std::vector<Member> members_;
};

}  // namespace hil::node
