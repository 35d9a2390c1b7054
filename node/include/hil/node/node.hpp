// One node framework for every process of a run (plant, controller, CAN bridge, virtual
// ESC, ground station). A node is a class with declared ports (ports.hpp) and a step; the
// framework owns the lifecycle (as ros2_control's: configure, activate, error), the waiting,
// the node-state topic, the end-of-run flush, the progress reports and the stats file.
//
//   construct  the node's constructor declares its ports, from the run loaded once
//              (config::LoadedRun);
//   configure  once, before readiness is awaited: the node starts what its readiness needs
//              (the bridge goes to INITIALIZATION);
//   listen     while its ports have not matched: what must not wait for DDS, sending
//              nothing (the bridge reads its bus, whose kernel queue holds a few hundred
//              frames: under 0.2 s of real-time ESC traffic); never blocks;
//   prepare    once they matched, while not ready, the waiting's work (the bridge asks its
//              ESCs for their node info, the plant accepts its motors' connections); never
//              blocks;
//   ready      every port matched every peer of the wiring table (wiring.hpp) and the
//              node's own condition holds (the bridge found its ESCs, the plant's peers are
//              ready), asked without side effects: published once as a state on hil/node_state;
//   activate   once, before the first step (the bridge goes OPERATIONAL);
//   run        step() until the node is done, the plant (the run's clock) has ended, a stop
//              is requested, or the node failed;
//   error      fail(kind, text) (a silent peer; by default an intruder too): the framework
//              raises the error event, logs it and ends the run with exit status 3;
//   end        end(), every output acknowledged, the final state, RUN/<node>_stats.json.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "hil/config/loaded_run.hpp"
#include "hil/node/ports.hpp"
#include "hil/node/topics.hpp"
#include "hil/node/wiring.hpp"

namespace hil::node {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// What a step asks for: wait until `on` has data, at most `within` (on == nullptr: sleep
// `within`; zero: step again at once).
struct Wake {
  Waitable* on = nullptr;
  Clock::duration within = Clock::duration::zero();
};

// Why a node's run ended early: the kind of the error event ("intruder", "peer_silent") and
// its words.
struct Failure {
  std::string kind;
  std::string text;
};

class Events;

class Node {
 public:
  virtual ~Node() = default;
  // For messages and the stats file: "plant", "controller", "esc3", ...
  virtual std::string name() const = 0;

  // The lifecycle hooks, in the order the framework calls them (see the top of this file).
  virtual void configure(Clock::time_point now) { (void)now; }
  virtual void listen(Clock::time_point now) { (void)now; }
  virtual void prepare(Clock::time_point now) { (void)now; }
  // Beyond the ports matching: may the node start? When not, says what it waits for.
  virtual bool ready(std::string& waiting_for) const {
    (void)waiting_for;
    return true;
  }
  virtual void activate(Clock::time_point now) { (void)now; }
  // Does what the inputs allow (never blocks); says what to wait for next.
  virtual Wake step(Clock::time_point now) = 0;
  virtual bool done() const = 0;
  // Last outputs before the flush (e.g. the plant's final state and "end" event).
  virtual void end(Clock::time_point now) { (void)now; }
  virtual std::uint64_t sim_time_ns() const { return 0; }
  // Node-specific fields of RUN/<node>_stats.json (the framework adds "published").
  virtual void stats(nlohmann::json& j) const { (void)j; }
  // Another participant writes a topic this node takes that has one owner (intruders();
  // the framework has logged it). A node that acts on its inputs fails (the default); the
  // recorder records it and goes on.
  virtual void intruded(Clock::time_point now, const std::string& who) {
    (void)now;
    fail("intruder", who);
  }
  // Where the framework raises the node's error event (nullptr: a node without events).
  virtual Events* events() { return nullptr; }

  // The first failure, once the node has failed; the run then ends with exit status 3.
  const std::optional<Failure>& failure() const { return failure_; }
  int exit_code() const { return failure_ ? 3 : 0; }

 protected:
  // Ends the node's run after this step (the first failure is the one reported).
  void fail(std::string kind, std::string text) {
    if (!failure_) failure_ = Failure{std::move(kind), std::move(text)};
  }

 private:
  std::optional<Failure> failure_;
};

// The error of a node that has just failed: the event on its events (at its simulated time)
// and the line in its log. Called by the framework once per failure.
void report_failure(Node& node, std::ostream& log);

// The node-state topic of one node: its own state, and the latest state of every peer.
class Lifecycle {
 public:
  Lifecycle(Ports& ports, NodeName me);
  void set(msg::LifecycleState s, std::uint64_t sim_time_ns, const std::string& detail = "");
  // Takes the peers' state changes.
  void poll();
  std::optional<msg::LifecycleState> peer(NodeName n) const;
  // How many state samples the peer has published so far (a restarted peer's count goes on).
  std::uint64_t peer_samples(NodeName n) const { return samples_[static_cast<int>(n)]; }
  // Every node of `nodes` (but this one) is ready or running; else the ones that are not.
  bool ready(NodeSet nodes, std::string& not_ready) const;
  bool plant_done() const;  // the run's clock has ended (ended or aborted)
  bool all_done(NodeSet nodes) const;  // every node of `nodes` but this one has ended or aborted

 private:
  NodeName me_;
  Output<topic::NodeState>& out_;
  Input<topic::NodeState>& in_;
  std::uint32_t seq_ = 0;
  std::optional<msg::LifecycleState> peers_[kNodeNames];
  std::uint64_t samples_[kNodeNames] = {};
  msg::NodeState sample_;
};

struct RunOptions {
  std::string run_dir;  // where <node>_stats.json goes
  // A DDS participant of the run: its ports are matched against the wiring table and its
  // state is published; nullptr for a node outside DDS (a virtual ESC).
  const Wiring* wiring = nullptr;
  Lifecycle* lifecycle = nullptr;
  NodeName as = NodeName::kPlant;
  std::chrono::seconds match_timeout{30};
  // Followers (controller, bridge) end when the plant has ended; the ground station ends
  // only when told (it records what the others flush).
  bool ends_with_plant = true;
  // A ground station started by hand (`hil node`, config remote_nodes): no launcher tells it
  // to stop, so it ends 2 s after every other node of the run has ended (their last samples
  // are flushed to it by then).
  bool ends_with_run = false;
  // Nodes the run restarts on purpose (a drill's process_kill with a restart): for a while
  // two participants carry such a node's name, the killed one until its lease ends.
  NodeSet restarted = 0;
  // Where the node's progress goes (progress.hpp): the launcher's pipe, or -1.
  int progress_fd = -1;
};

// The intruders among `writers` on the topics `me` takes (`inputs`): on a topic the wiring
// gives one publisher, a writer of a participant with another name, or of a second
// participant with the owner's name (unless the run restarts the owner). E.g. "hil/rotor_command:
// a second participant named 'controller' (GUID prefix 01.0f...)"; "" when there are none.
std::string intruders(const std::vector<dds::RemoteWriter>& writers, const std::vector<std::string>& inputs, const Wiring& wiring,
                      NodeSet restarted);

// RUN/<node>_stats.json: the node's stats, what its ports published, its exit code ("" run
// directory: nothing).
void write_node_stats(const Node& node, const Ports& ports, const std::string& run_dir, int exit_code);

// Runs `node` through its lifecycle. Returns the node's exit code (3 when a peer did not
// match within the timeout).
int run_node(Node& node, Ports& ports, const RunOptions& options, const std::atomic<bool>& stop, std::ostream& log);

// What a node process' main (nodes/node_main.hpp) hands the node it runs: the run, loaded
// once, and the process' own surroundings.
struct ProcessContext {
  const config::LoadedRun& run;
  const std::atomic<bool>& stop;
  std::ostream& log;
  int progress_fd = -1;  // --progress-fd: where the framework reports the node's progress
};

// One node process on DDS: the participant's ports, the node's lifecycle and the run
// options of the run configuration (stats into the run directory, the run's wiring table).
// A node process' main builds its node on `ports` (and `lifecycle`) and calls run().
class DdsProcess {
 public:
  DdsProcess(const ProcessContext& context, NodeName as);
  ~DdsProcess();
  DdsProcess(const DdsProcess&) = delete;
  DdsProcess& operator=(const DdsProcess&) = delete;
  // Runs the node. The DDS teardown that follows (the destructor) is bounded: Fast DDS 2.9
  // can livelock deleting a writer whose history still holds samples for a reader that died
  // without unmatching (a node killed in a drill, seen in the controller-kill drill); after
  // 5 s the process exits with the node's exit code, its stats and log already written.
  int run(Node& node);
  const Wiring& wiring() const { return wiring_; }

  Ports ports;
  Lifecycle lifecycle;
  RunOptions options;

 private:
  DdsProcess(const ProcessContext& context, const config::RunConfig& rc, NodeName as);
  const ProcessContext& context_;
  Wiring wiring_;
};

// The wiring table's peers this node's ports still miss, e.g.
// "hil/rotor_command: 1 of 2 readers (can_bridge, ground_station)"; "" when all matched.
std::string unmatched(const Ports& ports, const Wiring& wiring, NodeName me);

}  // namespace hil::node
