// The CAN bridge node (node framework, node/): rotor commands in -> DroneCAN on a CanBus;
// ESC frames -> ESC telemetry out; the bus -> hil/can_frames (the run log); bus statistics
// -> RUN/bridge_stats.json. The hil-can-bridge process runs it on SocketCAN and DDS; unit
// tests run it on the in-memory CAN bus and ports, on a simulated clock.
//
//   ready  discovery: every ESC answered GetNodeInfo (requests every 200 ms);
//   step   one command is one tick: the command (through the drills' fault link) and, in
//          lockstep, the GlobalTimeSync of the tick's end, then the wait for every Status
//          due by then (never blocking: the step says what it waits on), then telemetry;
//   end    the last frames; the count of what the run log lacks.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "hil/can/bridge.hpp"
#include "hil/can/bus_monitor.hpp"
#include "hil/can/can_bus.hpp"
#include "hil/can/can_fault_link.hpp"
#include "hil/can/can_readable.hpp"
#include "hil/can/frame_recorder.hpp"
#include "hil/config/loaded_run.hpp"
#include "hil/node/events.hpp"
#include "hil/node/node.hpp"

namespace hil::can {

class BridgeNode final : public node::Node {
 public:
  // `bus` must receive its own frames (receive own messages): the bridge records the bus
  // once, in bus order, and the real-time time sync learns when its message went out.
  BridgeNode(const config::LoadedRun& run, node::Ports& ports, CanBus& bus, std::ostream& log);
  std::string name() const override { return "bridge"; }  // RUN/bridge_stats.json
  // Discovery: INITIALIZATION, GetNodeInfo to every ESC until each has answered, then
  // OPERATIONAL (the framework gives up after its match timeout, exit 3).
  void configure(node::Clock::time_point now) override;
  void listen(node::Clock::time_point now) override;
  void prepare(node::Clock::time_point now) override;
  bool ready(std::string& waiting_for) const override;
  void activate(node::Clock::time_point now) override;
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return false; }  // until the plant has ended
  void end(node::Clock::time_point now) override;
  node::Events* events() override { return &events_; }
  std::uint64_t sim_time_ns() const override { return sim_end_us_ * 1000; }
  void stats(nlohmann::json& j) const override;

  const Bridge& bridge() const { return bridge_; }
  bool discovered() const { return discovered_; }
  std::uint64_t late_status() const { return late_status_; }
  bool late(std::size_t rotor) const { return late_[rotor]; }

 private:
  // A lockstep tick waiting for the Status due by its end.
  struct Tick {
    bool open = false;
    std::uint32_t seq = 0;
    std::uint64_t end_us = 0;
    node::Clock::time_point sent{}, deadline{};
    bool any_due = false;
  };

  std::uint64_t wall_us(node::Clock::time_point now) const;
  std::uint32_t discovery_uptime_s(node::Clock::time_point now) const;
  std::string missing_escs() const;
  static constexpr std::size_t kFramesPerPump = 256;  // about 25 ms of reading in the sandbox
  static constexpr std::size_t kFramesAtEnd = 65536;  // the last echoes, and what queued behind them
  std::size_t pump(std::uint64_t stamp_us, std::size_t max_frames = kFramesPerPump);  // frames read
  void send_all(const TxFrames& frames);
  void send_node_status(std::uint64_t clock_us, std::uint32_t uptime_s);
  nlohmann::json other_nodes_json() const;
  void update_can_faults(double t_s);
  void carry_out_esc_restarts(std::uint64_t t_us);
  void real_time_housekeeping(node::Clock::time_point now);
  node::Wake real_time_step(node::Clock::time_point now);
  void check_commands_alive(node::Clock::time_point now);
  void start_tick(const msg::RotorCommand& cmd, node::Clock::time_point now);
  void open_status_wait(node::Clock::time_point now);
  bool status_wait_over(node::Clock::time_point now);
  void close_tick(node::Clock::time_point now);
  void publish_telemetry(std::uint32_t seq, std::uint64_t t_us, std::uint64_t stamp_us);
  void publish_frames(const std::vector<Frame>& frames, std::uint64_t t_us);
  void publish_full_batches(std::uint64_t t_us);
  std::uint64_t frames_not_recorded() const;
  std::uint64_t next_on_grid(std::uint64_t t_us) const { return (t_us / status_period_us_ + 1) * status_period_us_; }

  const config::RunConfig& rc_;
  std::ostream& log_;
  const BridgeConfig cfg_;
  const int n_;
  const bool lockstep_;
  const std::uint64_t dt_us_, status_period_us_;
  const node::Clock::duration peer_timeout_;
  Bridge bridge_;
  CanBus& bus_;
  CanReadable readable_;
  BusMonitor monitor_;
  CanFaultLink faults_;
  FrameRecorder recorder_;

  node::Input<node::topic::RotorCommand>& commands_;
  node::Output<node::topic::EscTelemetry>& telemetry_;
  node::Output<node::topic::CanFrames>& frames_out_;
  node::Events events_;
  std::vector<bool> restart_sent_;  // per rc_.faults entry: its esc_restart requests went out

  node::Clock::time_point t0_{}, next_request_{}, last_node_status_{};  // last: the last NodeStatus of discovery
  bool discovered_ = false;  // every ESC answered GetNodeInfo
  msg::RotorCommand cmd_;
  msg::EscTelemetry tel_;
  msg::CanFrameBatch batch_;
  std::vector<Frame> chunk_;
  std::vector<double> w_;
  std::uint32_t batch_seq_ = 0, last_seq_ = 0;
  std::uint64_t frames_write_failed_ = 0;
  bool recording_ = false, commanded_ = false;
  node::Clock::time_point last_command_{};
  Tick tick_;
  std::vector<std::uint64_t> next_due_us_, wanted_, late_count_;
  std::vector<bool> late_, due_;
  std::uint64_t sim_end_us_ = 0, late_status_ = 0, not_recorded_ = 0;
  std::uint64_t superseded_commands_ = 0;  // real time: stale commands not sent
  double wall_s_ = 0.0;
  std::vector<double> bus_latency_us_;  // command frames out -> every due Status back (wall)
};

// The hil-can-bridge process: SocketCAN on rc.can_iface, ports on DDS. Returns 0 when the
// run ended, 3 when a peer (controller, plant or an ESC at start) was lost, 2 for a bad
// configuration or a missing CAN interface.
int run_bridge_node(const node::ProcessContext& context);

}  // namespace hil::can
