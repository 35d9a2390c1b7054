#include "hil/node/in_process.hpp"

#include <algorithm>

namespace hil::node {

InProcessRun::InProcessRun(MemoryBus& bus, std::string run_dir, Clock::time_point start)
    : bus_(bus), run_dir_(std::move(run_dir)), now_(start) {}

void InProcessRun::add(Node& node, Ports& ports, Lifecycle& lifecycle, NodeName as, bool ends_with_plant, std::ostream& log) {
  members_.push_back({&node, &ports, &lifecycle, as, ends_with_plant, &log});
}

bool InProcessRun::plant_ended() const {
  for (const Member& m : members_) {
    if (m.as == NodeName::kPlant) return m.ended;
  }
  return false;
}

// configure -> ready, as run_node: the node's own condition (the plant's: every peer ready)
// on the lifecycle states of the others. Ports on one bus match as they are declared.
bool InProcessRun::await_ready(Result& r, Clock::duration timeout) {
  std::vector<bool> ready(members_.size(), false);
  const Clock::time_point deadline = now_ + timeout;
  std::vector<std::string> why(members_.size());
  for (Member& m : members_) m.node->configure(now_);
  while (now_ <= deadline) {
    for (std::size_t i = 0; i < members_.size(); ++i) {
      Member& m = members_[i];
      if (ready[i]) continue;
      m.lifecycle->poll();
      m.node->prepare(now_);
      if (!m.node->ready(why[i])) continue;
      ready[i] = true;
      m.lifecycle->set(msg::NODE_READY, 0);
      *m.log << m.node->name() << ": ready (in process)" << std::endl;
      m.node->activate(now_);
    }
    if (std::all_of(ready.begin(), ready.end(), [](bool b) { return b; })) return true;
    now_ += 1ms;
  }
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (ready[i]) continue;
    r.not_ready = members_[i].node->name() + ": not ready: " + why[i];
    break;
  }
  return false;
}

// run -> end, as run_node: the last outputs, the final state, the stats.
void InProcessRun::finish(Member& m, bool stopped) {
  if (m.node->failure()) report_failure(*m.node, *m.log);
  m.node->end(now_);
  m.exit_code = m.node->exit_code();
  const bool normal = m.exit_code == 0 && (!stopped || !m.ends_with_plant);
  m.lifecycle->set(normal ? msg::NODE_ENDED : msg::NODE_ABORTED, m.node->sim_time_ns());
  write_node_stats(*m.node, *m.ports, run_dir_, m.exit_code);
  m.ended = true;
}

InProcessRun::Result InProcessRun::run(const std::atomic<bool>& stop, Clock::duration limit,
                                       const std::function<void()>& on_round) {
  Result r;
  r.ready = await_ready(r, 30s);
  if (!r.ready) {
    for (Member& m : members_) {
      m.lifecycle->set(msg::NODE_ABORTED, 0, "not ready");
      write_node_stats(*m.node, *m.ports, run_dir_, 3);
      r.exit_codes.push_back(3);
    }
    return r;
  }
  const Clock::time_point end = now_ + limit;
  // A node asking for no wait is stepped again at once, a few times at most: one turn of
  // the plant is the end of tick k and the start of tick k + 1.
  constexpr int kStepsPerTurn = 4;
  while (!stop && now_ <= end) {
    const std::uint64_t writes = bus_.writes();
    Clock::duration sleep = Clock::duration::max();
    bool any = false;
    for (Member& m : members_) {
      if (m.ended) continue;
      any = true;
      m.lifecycle->poll();
      const bool others_ended =
          std::all_of(members_.begin(), members_.end(), [&](const Member& o) { return &o == &m || o.ended; });
      if ((m.ends_with_plant && m.as != NodeName::kPlant && plant_ended()) || (!m.ends_with_plant && others_ended) ||
          m.node->done() || m.node->failure()) {
        finish(m, false);
        continue;
      }
      for (int k = 0; k < kStepsPerTurn; ++k) {
        const Wake w = m.node->step(now_);
        if (!m.running) {
          m.lifecycle->set(msg::NODE_RUNNING, m.node->sim_time_ns());
          m.running = true;
        }
        if (m.node->done() || m.node->failure()) {
          finish(m, false);
          break;
        }
        const bool again = w.on == nullptr && w.within == Clock::duration::zero();
        const bool has_data = w.on != nullptr && w.on->wait(Clock::duration::zero());
        if (!again) {
          sleep = std::min(sleep, has_data ? Clock::duration::zero() : w.within);
          break;
        }
        if (k == kStepsPerTurn - 1) sleep = Clock::duration::zero();
      }
    }
    if (!any) break;
    if (on_round) on_round();
    now_ += bus_.writes() != writes || sleep == Clock::duration::zero() ? Clock::duration(1us)
            : sleep == Clock::duration::max()                          ? Clock::duration(1ms)
                                                                       : sleep;
  }
  // Stopped or out of time: the followers first, the recorder last (it records their ends).
  for (const bool recorder : {false, true}) {
    for (Member& m : members_) {
      if (!m.ended && m.ends_with_plant != recorder) finish(m, true);
    }
  }
  for (const Member& m : members_) r.exit_codes.push_back(m.exit_code);
  return r;
}

}  // namespace hil::node
