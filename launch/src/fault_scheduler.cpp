#include "hil/launch/fault_scheduler.hpp"

#include <cstdio>
#include <limits>
#include <utility>

#include "hil/config/run_nodes.hpp"

namespace hil::launch {

namespace {

// "0.2 s of wall time" or "1 s": how long an outage lasts, on the clock that times it.
std::string outage_text(const config::Fault& f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", f.duration_s);
  return std::string(buf) + (stops_the_clock(f.node) ? " s of wall time" : " s");
}

}  // namespace

bool stops_the_clock(const std::string& node) {
  const config::RunNode* n = config::run_node(node);
  return n != nullptr && n->stops_the_clock;
}

FaultScheduler::FaultScheduler(std::vector<config::Fault> faults, std::set<std::string> nodes, std::string babble_iface)
    : faults_(std::move(faults)), nodes_(std::move(nodes)), babble_iface_(std::move(babble_iface)) {}

std::vector<ProcessAction> FaultScheduler::due(double sim_s, double wall_s) {
  std::vector<ProcessAction> out;
  for (; next_fault_ < faults_.size() && faults_[next_fault_].t_s <= sim_s; ++next_fault_) {
    start_fault(faults_[next_fault_], wall_s, out);
  }
  end_outages(sim_s, wall_s, out);
  if (babbling_ && sim_s >= babble_until_sim_s_) {
    babbling_ = false;
    out.push_back({ActionKind::kBabbleStop, "", "can_babble ends"});
  }
  return out;
}

void FaultScheduler::start_fault(const config::Fault& f, double wall_s, std::vector<ProcessAction>& out) {
  const Pending back{stops_the_clock(f.node), stops_the_clock(f.node) ? wall_s + f.duration_s : f.t_s + f.duration_s, f.node,
                     f.kind == config::FaultKind::kProcessFreeze};
  if (f.kind == config::FaultKind::kProcessKill && nodes_.count(f.node)) {
    down_.insert(f.node);
    out.push_back(
        {ActionKind::kKill, f.node, "process_kill " + f.node + (f.duration_s > 0 ? ", restart in " + outage_text(f) : "")});
    if (f.duration_s > 0) pending_.push_back(back);  // 0: never restarted
  } else if (f.kind == config::FaultKind::kProcessFreeze && nodes_.count(f.node)) {
    down_.insert(f.node);
    out.push_back({ActionKind::kFreeze, f.node, "process_freeze " + f.node + " for " + outage_text(f)});
    pending_.push_back(back);
  } else if (f.kind == config::FaultKind::kCanBabble && !babble_iface_.empty()) {
    babbling_ = true;
    babble_until_sim_s_ = f.duration_s > 0 ? f.t_s + f.duration_s : std::numeric_limits<double>::infinity();
    out.push_back({ActionKind::kBabbleStart, "", "can_babble: cangen flooding " + babble_iface_});
  }
}

void FaultScheduler::end_outages(double sim_s, double wall_s, std::vector<ProcessAction>& out) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if ((it->wall_clock ? wall_s : sim_s) < it->due_s) {
      ++it;
      continue;
    }
    out.push_back(it->resume ? ProcessAction{ActionKind::kResume, it->node, "resume " + it->node}
                             : ProcessAction{ActionKind::kRestart, it->node, "restart " + it->node});
    down_.erase(it->node);
    it = pending_.erase(it);
  }
}

bool FaultScheduler::down(const std::string& node) const { return down_.count(node) > 0; }

std::vector<std::string> FaultScheduler::still_frozen() const {
  std::vector<std::string> out;
  for (const Pending& p : pending_) {
    if (p.resume) out.push_back(p.node);
  }
  return out;
}

}  // namespace hil::launch
