// Node logic in one process: nodes on a MemoryBus, stepped in turn on a simulated clock.
// When a whole round of steps wrote nothing, every node waits: the clock jumps to the
// earliest time a node asked to be woken (its Wake::within), so a 10 s peer timeout costs
// no wall time. Deterministic: the same nodes and inputs give the same run. Each node goes
// through the framework's lifecycle: configured when added, prepared until ready, activated,
// then stepped until done or failed (its failure reported as run_node reports it); a node
// added with its Lifecycle publishes its states as under run_node (the plant waits for them).
#pragma once

#include <algorithm>
#include <functional>
#include <sstream>
#include <vector>

#include "hil/node/events.hpp"
#include "hil/node/node.hpp"

namespace hil::node::testing {

class Harness {
 public:
  explicit Harness(MemoryBus& bus, Clock::time_point start = Clock::time_point{} + 1h) : bus_(bus), now_(start) {}
  void add(Node& n, Lifecycle* lifecycle = nullptr) {
    n.configure(now_);
    nodes_.push_back({&n, lifecycle});
  }
  Clock::time_point now() const { return now_; }
  // The lines run_node would have logged for the nodes' failures.
  std::string failures() const { return log_.str(); }
  void advance(Clock::duration d) { now_ += d; }

  // Steps until `until()` holds (true), every node is done, or `limit` of simulated clock
  // passed (false).
  bool run(const std::function<bool()>& until, Clock::duration limit) {
    const Clock::time_point end = now_ + limit;
    while (now_ <= end) {
      if (until()) return true;
      const std::uint64_t writes = bus_.writes();
      Clock::duration sleep = Clock::duration::max();
      bool any = false;
      for (Member& m : nodes_) {
        Node* n = m.node;
        if (n->done() || m.failed) continue;
        any = true;
        if (m.lifecycle) m.lifecycle->poll();
        if (!m.active) {
          std::string why;
          n->prepare(now_);
          if (!n->ready(why)) {
            sleep = std::min(sleep, Clock::duration(1ms));
            continue;
          }
          if (m.lifecycle) m.lifecycle->set(msg::NODE_READY, 0);
          n->activate(now_);
          m.active = true;
        }
        const Wake w = n->step(now_);
        if (m.lifecycle && !m.running) m.lifecycle->set(msg::NODE_RUNNING, n->sim_time_ns());
        m.running = true;
        if (n->failure()) {
          report_failure(*n, log_);
          m.failed = true;
          continue;
        }
        const bool has_data = w.on != nullptr && w.on->wait(Clock::duration::zero());
        sleep = std::min(sleep, has_data ? Clock::duration::zero() : w.within);
      }
      if (!any) return until();
      if (bus_.writes() != writes || sleep == Clock::duration::zero()) {
        now_ += 1us;  // time moves, if only a little, with every round that did something
        continue;
      }
      now_ += sleep == Clock::duration::max() ? 1ms : sleep;
    }
    return until();
  }

 private:
  struct Member {
    Node* node;
    Lifecycle* lifecycle = nullptr;
    bool active = false, running = false, failed = false;
  };
  MemoryBus& bus_;
  Clock::time_point now_;
  std::vector<Member> nodes_;
  std::ostringstream log_;  // the failures' lines
};

}  // namespace hil::node::testing
