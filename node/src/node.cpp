#include "hil/node/node.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

#include "hil/node/events.hpp"
#include "hil/node/progress.hpp"

namespace hil::node {

nlohmann::json Ports::published() const {
  nlohmann::json j = nlohmann::json::object();
  for (const OutputInfo& o : outputs_) {
    // Narration and state are not run data a recorder must hold sample for sample.
    if (o.delivery != dds::Delivery::kEverySample || std::string(o.topic) == dds::topics::kRunEvent) continue;
    j[o.topic] = o.written_and_failed().first;
  }
  return j;
}

std::uint64_t Ports::failed_writes() const {
  std::uint64_t n = 0;
  for (const OutputInfo& o : outputs_) n += o.written_and_failed().second;
  return n;
}

Lifecycle::Lifecycle(Ports& ports, NodeName me)
    : me_(me), out_(ports.output<topic::NodeState>()), in_(ports.input<topic::NodeState>()) {}

void Lifecycle::set(msg::LifecycleState s, std::uint64_t sim_time_ns, const std::string& detail) {
  msg::NodeState m;
  m.sim_time_ns(sim_time_ns);
  m.seq(seq_++);
  m.node(to_string(me_));
  m.state(s);
  m.detail(detail.substr(0, 120));
  out_.write(m);
}

void Lifecycle::poll() {
  while (in_.take(sample_)) {
    for (int k = 0; k < kNodeNames; ++k) {
      if (std::string(sample_.node()) != to_string(static_cast<NodeName>(k))) continue;
      peers_[k] = sample_.state();
      ++samples_[k];
    }
  }
}

std::optional<msg::LifecycleState> Lifecycle::peer(NodeName n) const { return peers_[static_cast<int>(n)]; }

bool Lifecycle::ready(NodeSet nodes, std::string& not_ready) const {
  NodeSet missing = 0;
  for (int k = 0; k < kNodeNames; ++k) {
    const auto n = static_cast<NodeName>(k);
    if (!(nodes & bit(n)) || n == me_) continue;
    const auto s = peers_[k];
    if (!s || (*s != msg::NODE_READY && *s != msg::NODE_RUNNING)) missing |= bit(n);
  }
  if (missing) not_ready = names(missing) + " not ready";
  return missing == 0;
}

bool Lifecycle::all_done(NodeSet nodes) const {
  for (int k = 0; k < kNodeNames; ++k) {
    const auto n = static_cast<NodeName>(k);
    if (!(nodes & bit(n)) || n == me_) continue;
    const auto s = peers_[k];
    if (!s || (*s != msg::NODE_ENDED && *s != msg::NODE_ABORTED)) return false;
  }
  return true;
}

bool Lifecycle::plant_done() const {
  const auto s = peers_[static_cast<int>(NodeName::kPlant)];
  return s && (*s == msg::NODE_ENDED || *s == msg::NODE_ABORTED);
}

namespace {
std::optional<dds::SecurityFiles> security_of(const config::RunConfig& rc, NodeName as) {
  if (rc.security_dir.empty()) return std::nullopt;
  return dds::security_files(rc.security_dir, security_identity(as, rc.wiring));
}
}  // namespace

DdsProcess::DdsProcess(const ProcessContext& context, NodeName as)
    : DdsProcess(context, context.run.config, as) {}

DdsProcess::DdsProcess(const ProcessContext& context, const config::RunConfig& rc, NodeName as)
    : ports(rc.domain_id, to_string(as),
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(rc.discovery_announcement_s)),
            security_of(rc, as), rc.time_mode == config::TimeMode::kLockstep ? dds::Pace::kLockstep : dds::Pace::kRealtime),
      lifecycle(ports, as),
      context_(context),
      wiring_(Wiring::of(rc)) {
  options.progress_fd = context.progress_fd;
  options.run_dir = rc.run_dir;
  options.wiring = &wiring_;
  options.lifecycle = &lifecycle;
  options.as = as;
  options.match_timeout = std::chrono::seconds(static_cast<long>(std::ceil(rc.ready_timeout_s)));
  options.ends_with_run = as == NodeName::kGroundStation &&
                          std::find(rc.remote_nodes.begin(), rc.remote_nodes.end(), to_string(as)) != rc.remote_nodes.end();
  for (const config::Fault& f : rc.faults) {
    const auto n = node_named(f.node);
    if (f.kind == config::FaultKind::kProcessKill && f.duration_s > 0.0 && n) options.restarted |= bit(*n);
  }
}

namespace {
volatile std::sig_atomic_t g_exit_code = 0;
}  // namespace

int DdsProcess::run(Node& node) {
  const int exit_code = run_node(node, ports, options, context_.stop, context_.log);
  g_exit_code = exit_code;
  return exit_code;
}

// The members (the participant and its endpoints) are deleted after this body: the teardown.
DdsProcess::~DdsProcess() {
  std::cout.flush();
  std::cerr.flush();
  struct sigaction sa {};
  sa.sa_handler = [](int) { _exit(g_exit_code); };
  sigaction(SIGALRM, &sa, nullptr);
  alarm(5);
}

std::string unmatched(const Ports& ports, const Wiring& wiring, NodeName me) {
  std::string out;
  for (const auto& p : ports.all()) {
    const bool output = p->is_output();
    if (output ? !wiring.publishes(me, p->topic()) : !wiring.takes(me, p->topic())) continue;
    const int want = output ? wiring.takers(p->topic()) : wiring.publishers(p->topic());
    if (p->matched() >= want) continue;
    NodeSet peers = 0;
    for (const Route& r : wiring.routes()) {
      if (std::string(r.topic) == p->topic()) peers = output ? r.takers : r.publishers;
    }
    out += (out.empty() ? "" : "; ") + std::string(p->topic()) + ": " + std::to_string(p->matched()) + " of " +
           std::to_string(want) + (output ? " readers (" : " writers (") + names(peers) + ")";
  }
  return out;
}

std::string intruders(const std::vector<dds::RemoteWriter>& writers, const std::vector<std::string>& inputs, const Wiring& wiring,
                      NodeSet restarted) {
  std::string out;
  for (const Route& r : wiring.routes()) {
    if (std::popcount(r.publishers) != 1 || std::find(inputs.begin(), inputs.end(), r.topic) == inputs.end()) continue;
    // Every node's own state, whoever is on the run (a replay's player too): never one owner.
    if (std::string(r.topic) == topic::kNodeStateName) continue;
    const auto owner = static_cast<NodeName>(std::countr_zero(r.publishers));
    std::vector<std::string> owner_prefixes;
    for (const dds::RemoteWriter& w : writers) {
      if (w.topic != r.topic || w.participant.empty()) continue;  // unnamed: its participant is still being discovered
      std::string why;
      if (w.participant != to_string(owner)) {
        why = "a writer of participant '" + w.participant + "'";
      } else if (std::find(owner_prefixes.begin(), owner_prefixes.end(), w.guid_prefix) == owner_prefixes.end()) {
        owner_prefixes.push_back(w.guid_prefix);
        if (owner_prefixes.size() > 1 && !(restarted & bit(owner))) why = "a second participant named '" + w.participant + "'";
      }
      if (!why.empty()) {
        out += (out.empty() ? "" : "; ") + std::string(r.topic) + " (owner: " + to_string(owner) + "): " + why +
               " (GUID prefix " + w.guid_prefix + ")";
      }
    }
  }
  return out;
}

namespace {

// The intruders on the node's inputs, looked for when discovery changed (at most every
// 100 ms); the node is told of each new finding once.
class IntruderWatch {
 public:
  void check(Node& node, const Ports& ports, const RunOptions& o, Clock::time_point now, std::ostream& log) {
    const dds::DiscoveredWriters* d = ports.discovered();
    if (d == nullptr || o.wiring == nullptr || now < next_ || d->changes() == seen_) return;
    next_ = now + 100ms;
    seen_ = d->changes();
    std::vector<std::string> inputs;
    for (const auto& p : ports.all()) {
      if (!p->is_output()) inputs.emplace_back(p->topic());
    }
    const std::string who = intruders(d->snapshot(), inputs, *o.wiring, o.restarted);
    if (who.empty() || who == reported_) return;
    reported_ = who;
    log << node.name() << ": intruder: " << who << std::endl;
    node.intruded(now, who);
  }

 private:
  Clock::time_point next_{};
  std::uint64_t seen_ = 0;
  std::string reported_;
};

// configure -> ready: every port matched and the node's own condition holds.
bool await_ready(Node& node, Ports& ports, const RunOptions& o, const std::atomic<bool>& stop, std::ostream& log) {
  const auto start = Clock::now();
  const auto deadline = start + o.match_timeout;
  std::string why;
  node.configure(start);
  while (!stop) {
    if (o.lifecycle) o.lifecycle->poll();
    why = o.wiring ? unmatched(ports, *o.wiring, o.as) : "";
    // The node's own waiting starts once its ports matched: the bridge's discovery frames
    // (and so its NodeStatus transfer ids in the lockstep run) do not depend on how long
    // DDS took to match.
    if (why.empty()) {
      node.prepare(Clock::now());
    } else {
      node.listen(Clock::now());
    }
    if (why.empty() && node.ready(why)) {
      if (o.lifecycle) o.lifecycle->set(msg::NODE_READY, 0);
      log << node.name() << ": ready after " << std::chrono::duration<double>(Clock::now() - start).count() << " s" << std::endl;
      node.activate(Clock::now());
      return true;
    }
    if (Clock::now() > deadline) {
      log << node.name() << ": not ready within " << o.match_timeout.count() << " s: " << why << std::endl;
      return false;
    }
    // 20 ms: readiness is not latency-critical, and in the sandbox (one CPU, ~100 us a
    // context switch) ten nodes polling every 2 ms took half the CPU their discovery needed.
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The node's simulated time for the launcher, every 50 ms of wall time while it runs
// (a drill's process faults are timed by it).
class ProgressReports {
 public:
  explicit ProgressReports(int fd) : writer_(fd) {}
  void after_step(const Node& node, Clock::time_point now) {
    if (now < next_) return;
    if (next_ == Clock::time_point{}) start_ = now;
    next_ = now + 50ms;
    writer_.report({node.sim_time_ns(), static_cast<std::uint64_t>(std::chrono::nanoseconds(now - start_).count())});
  }
  std::uint64_t dropped() const { return writer_.dropped(); }

 private:
  ProgressWriter writer_;  // fd -1: the reports go nowhere
  Clock::time_point start_{}, next_{};
};

void write_stats(const Node& node, const Ports& ports, const RunOptions& o, int exit_code) {
  write_node_stats(node, ports, o.run_dir, exit_code);
}

}  // namespace

void write_node_stats(const Node& node, const Ports& ports, const std::string& run_dir, int exit_code) {
  if (run_dir.empty()) return;
  nlohmann::json j = nlohmann::json::object();
  node.stats(j);
  if (!ports.all().empty()) {
    j["published"] = ports.published();
    j["failed_writes"] = ports.failed_writes();
  }
  j["exit_code"] = exit_code;
  std::ofstream(run_dir + "/" + node.name() + "_stats.json") << j.dump(2) << "\n";
}

void report_failure(Node& node, std::ostream& log) {
  const Failure& f = *node.failure();
  if (Events* e = node.events()) e->error(node.sim_time_ns(), f.kind, f.text);
  log << node.name() << ": " << f.kind << " at t = " << 1e-9 * static_cast<double>(node.sim_time_ns()) << " s: " << f.text
      << ", stopping" << std::endl;
}

int run_node(Node& node, Ports& ports, const RunOptions& o, const std::atomic<bool>& stop, std::ostream& log) {
  if (!await_ready(node, ports, o, stop, log)) {
    if (o.lifecycle) o.lifecycle->set(msg::NODE_ABORTED, 0, "not ready");
    write_stats(node, ports, o, 3);
    return stop ? 0 : 3;
  }
  bool running = false;
  IntruderWatch watch;
  ProgressReports progress(o.progress_fd);
  std::optional<Clock::time_point> others_ended;
  while (!stop && !node.done() && !node.failure()) {
    if (o.lifecycle) {
      o.lifecycle->poll();
      if (o.ends_with_plant && o.as != NodeName::kPlant && o.lifecycle->plant_done()) break;
      if (o.ends_with_run && o.wiring && !others_ended && o.lifecycle->all_done(o.wiring->nodes())) others_ended = Clock::now();
      if (others_ended && Clock::now() - *others_ended > 2s) break;
    }
    watch.check(node, ports, o, Clock::now(), log);
    if (node.done() || node.failure()) break;
    const Clock::time_point now = Clock::now();
    const Wake w = node.step(now);
    if (!running && o.lifecycle) {
      o.lifecycle->set(msg::NODE_RUNNING, node.sim_time_ns());
      running = true;
    }
    progress.after_step(node, now);
    if (node.done() || node.failure()) break;
    if (w.on != nullptr) {
      w.on->wait(w.within);
    } else if (w.within > Clock::duration::zero()) {
      std::this_thread::sleep_for(w.within);
    }
  }
  if (node.failure()) report_failure(node, log);
  if (progress.dropped() > 0)
    log << node.name() << ": " << progress.dropped() << " progress reports not taken (the launcher's pipe was full or closed)"
        << std::endl;
  node.end(Clock::now());
  const int exit_code = node.exit_code();
  // The state goes out before the flush: followers end on it, and a reader that died
  // without unmatching (a killed node, until its lease runs out) holds up the flush.
  // A node that ends only when told (the ground station) ends normally on a stop.
  const bool normal = exit_code == 0 && (!stop || !o.ends_with_plant);
  if (o.lifecycle) o.lifecycle->set(normal ? msg::NODE_ENDED : msg::NODE_ABORTED, node.sim_time_ns());
  // The stats before the flush: a flush held up by a dead reader may outlast the launcher's
  // grace, and the stats (what was published) are known already.
  write_stats(node, ports, o, exit_code);
  ports.flush(5s);
  return exit_code;
}

}  // namespace hil::node
