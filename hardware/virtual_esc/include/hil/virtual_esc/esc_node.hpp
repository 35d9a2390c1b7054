// The virtual ESC node (node framework, node/; no DDS ports: an ESC is on CAN and the motor
// wiring only): one VirtualEsc on a CanBus, its motor's substeps over the motor wiring to the
// plant. Lockstep: time advances with the bridge's GlobalTimeSync (a restarted ESC takes its
// clock from the first one it hears); without a sync for 3/4 of the peer timeout the ESC
// runs on its own clock, so its 200 ms command timeout still acts. Real time: the monotonic
// clock. The hil-virtual-esc process runs it on SocketCAN; unit tests on the in-memory bus.
#pragma once

#include <atomic>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hil/can/can_bus.hpp"
#include "hil/can/can_readable.hpp"
#include "hil/config/run_config.hpp"
#include "hil/node/node.hpp"
#include "hil/plant/motor_wiring.hpp"
#include "hil/virtual_esc/virtual_esc.hpp"

namespace hil::can {

// The kernel filters of an ESC with this node id: esc.RPMCommand, RawCommand and
// GlobalTimeSync from any node, service requests addressed to it.
std::vector<Filter> esc_filters(std::uint8_t node_id);

class EscNode final : public node::Node {
 public:
  // `wiring` may be null (no plant: unit tests). configuration_error() says what is wrong
  // with the run's configuration for this ESC ("" when nothing).
  EscNode(const config::LoadedRun& run, int rotor_index, bool restarted, CanBus& bus, plant::MotorWiringClient* wiring,
          std::ostream& log);
  const std::string& configuration_error() const { return config_error_; }
  // Users read rotors 1-based (rotor 1 = index 0): RUN/esc1_stats.json is rotor 1's.
  std::string name() const override { return "esc" + std::to_string(rotor_ + 1); }
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return false; }  // until stopped
  std::uint64_t sim_time_ns() const override { return esc_.time_us() * 1000; }
  void stats(nlohmann::json& j) const override;

  const VirtualEsc& esc() const { return esc_; }
  bool own_clock() const { return own_clock_; }

 private:
  static VirtualEsc make_esc(const config::LoadedRun& run, int rotor_index, bool restarted);
  void schedule_faults();
  std::uint64_t now_us(node::Clock::time_point now) const;
  void follow_time_sync(node::Clock::time_point now);
  void log_changes();
  void log_service_event(const VirtualEsc::ServiceEvent& e);
  void wire(node::Clock::time_point now);

  const config::RunConfig& rc_;
  const int rotor_;
  const bool lockstep_;
  const std::string me_;
  std::ostream& log_;
  VirtualEsc esc_;
  CanBus& bus_;
  CanReadable readable_;
  plant::MotorWiringClient* wiring_;
  std::uint8_t filtered_node_id_;  // the node id the kernel filters are for
  std::string config_error_;
  const node::Clock::duration sync_lost_after_;

  bool started_ = false;
  node::Clock::time_point t0_{}, last_sync_wall_{}, own_clock_since_{}, last_connect_try_{};
  std::uint64_t last_sync_us_ = 0, own_clock_from_us_ = 0, wiring_t_us_ = 0;
  bool own_clock_ = false, wiring_sent_once_ = false, timed_out_ = false;
  std::vector<const char*> scheduled_names_;  // the drill's names of the faults scheduled, in order
  std::size_t faults_logged_ = 0;
  std::uint64_t events_logged_ = 0;
  std::uint64_t tx_failed_ = 0, command_timeouts_ = 0;
};

// Every virtual ESC of a run in one process (issue 15). Each keeps its own node id, SocketCAN
// socket and motor wiring connection, so the bus and the plant see the same ESCs as with one
// process each; but one wake-up serves every socket that has frames, where each process woke
// for every frame (in the vcan sandbox a context switch costs about 100 us). The launcher
// uses it unless a drill kills, freezes or restarts an ESC process.
class EscGroupNode final : public node::Node {
 public:
  // `fds`: the ESCs' sockets, in the order of `escs`, polled together; `wiring` (may be
  // null): the motor wiring connection they share, flushed after each step.
  EscGroupNode(std::vector<EscNode*> escs, std::vector<int> fds, plant::MotorWiringClient* wiring, std::string run_dir);
  std::string name() const override { return "escs"; }
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return false; }  // until stopped
  std::uint64_t sim_time_ns() const override { return escs_.front()->sim_time_ns(); }
  // Each ESC's RUN/escN_stats.json, as its own process writes it (the framework writes the
  // group's RUN/escs_stats.json).
  void end(node::Clock::time_point now) override;
  void stats(nlohmann::json& j) const override;

 private:
  // Waits for any of the sockets; remembers which had frames. Raw fds suffice though
  // SocketCan reads ahead: an ESC steps again while its receive gives a frame, so when the
  // group waits, no ESC holds frames read ahead.
  class AnyReadable final : public node::Waitable {
   public:
    explicit AnyReadable(std::vector<int> fds) : fds_(std::move(fds)), readable_(fds_.size(), 1) {}
    bool wait(std::chrono::nanoseconds timeout) override;
    bool take(std::size_t i) { return std::exchange(readable_[i], 0) != 0; }

   private:
    std::vector<int> fds_;
    std::vector<char> readable_;
  };
  std::vector<EscNode*> escs_;
  plant::MotorWiringClient* wiring_;
  AnyReadable readable_;
  // An ESC steps when its socket had frames, it asked to step again, or its wait is over.
  std::vector<char> again_;
  std::vector<node::Clock::time_point> due_;
  std::string run_dir_;
  std::uint64_t steps_ = 0, esc_steps_ = 0;
};

// The hil-virtual-esc process: serves rotor `rotor_index` of the run's airframe as DroneCAN
// node esc_node_id_base + index on rc.can_iface until `stop`. Returns 0; throws ConfigError
// for a configuration it cannot serve (the process exits with status 2).
int run_esc_node(const node::ProcessContext& context, int rotor_index, bool restarted);
// `hil-virtual-esc --all-rotors`: every rotor of the airframe in one EscGroupNode.
int run_esc_group(const node::ProcessContext& context);

}  // namespace hil::can
