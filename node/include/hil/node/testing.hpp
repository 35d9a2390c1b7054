// Node logic in one process: nodes on a MemoryBus, stepped in turn on a simulated clock.
// When a whole round of steps wrote nothing, every node waits: the clock jumps to the
// earliest time a node asked to be woken (its Wake::within), so a 10 s peer timeout costs
// no wall time. Deterministic: the same nodes and inputs give the same run.
#pragma once

#include <algorithm>
#include <functional>
#include <vector>

#include "hil/node/node.hpp"

namespace hil::node::testing {

class Harness {
 public:
  explicit Harness(MemoryBus& bus, Clock::time_point start = Clock::time_point{} + 1h) : bus_(bus), now_(start) {}
  void add(Node& n) { nodes_.push_back(&n); }
  Clock::time_point now() const { return now_; }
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
      for (Node* n : nodes_) {
        if (n->done()) continue;
        any = true;
        const Wake w = n->step(now_);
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
  MemoryBus& bus_;
  Clock::time_point now_;
  std::vector<Node*> nodes_;
};

}  // namespace hil::node::testing
