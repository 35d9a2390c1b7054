// The CAN bridge's logic (docs/dronecan.md): rotor commands -> esc.RPMCommand (default) or
// esc.RawCommand frames plus the lockstep GlobalTimeSync, or in real time a GlobalTimeSync as
// the DSDL defines it; its own NodeStatus at 1 Hz; ESC frames -> per-rotor telemetry
// (speed, failure flags, health, error counts, age of the last Status, online). Frames from
// sources that are not configured ESCs, of other types, or malformed are counted and
// ignored. Pure logic (no sockets); the hil-can-bridge process wraps it. Priorities:
// hil/can/priorities.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hil/can/bus_load.hpp"
#include "hil/can/receiver.hpp"
#include "hil/can/transmit.hpp"

namespace hil::can {

struct BridgeConfig {
  std::uint8_t node_id = 10;
  std::vector<std::uint8_t> esc_node_ids;      // index = rotor; default 20 + i
  bool raw_command = false;                    // RawCommand (int14, % of max speed) instead of RPMCommand
  std::vector<double> max_speed_radps;         // per rotor, for RawCommand scaling
  std::uint64_t offline_timeout_us = 300'000;  // an ESC whose Status stops this long is offline
  double node_status_rate_hz = 1.0;            // NodeStatus (DSDL: at least every 1000 ms)
  // Real time: GlobalTimeSync period (DSDL: between MIN_BROADCASTING_PERIOD_MS 40 and
  // MAX_BROADCASTING_PERIOD_MS 1100; 500 ms leaves room for a late loop on either side).
  std::uint64_t time_sync_period_us = 500'000;
  // Its GetNodeInfo answer to any node (a GUI tool's node list): hardware_version.unique_id
  // and the program's version.
  std::array<std::uint8_t, 16> unique_id{};
  std::uint8_t software_major = 0, software_minor = 0;
};

struct RotorLink {
  double omega_radps = 0.0;         // from the last esc.Status
  std::uint32_t failure_flags = 0;  // from the last esc.StatusExtended
  std::uint8_t health = 0;          // NodeStatus health (0 OK .. 3 CRITICAL)
  std::uint32_t error_count = 0;
  float voltage_v = 0.0f, current_a = 0.0f, temperature_k = 0.0f;
  std::uint8_t power_rating_pct = 0;
  std::uint64_t last_status_us = 0;
  bool seen = false;
  bool online = false;
  bool node_info = false;  // answered GetNodeInfo (discovery)
  std::uint32_t restarts_confirmed = 0;  // RestartNode answered ok
  std::uint64_t status_count = 0;
};

struct BridgeStats {
  std::uint64_t tx_frames = 0, rx_frames = 0;
  std::uint64_t tx_command_frames = 0, tx_sync_frames = 0;
  std::uint64_t rx_status = 0, rx_status_extended = 0, rx_node_status = 0;
  std::uint64_t tx_node_status = 0;
  std::uint64_t foreign_frames = 0;  // from a node that is not a configured ESC
  std::uint64_t node_info_answered = 0;     // GetNodeInfo requests of other nodes answered
  std::uint64_t node_info_not_answered = 0;  // arrived while kMaxPendingRequests waited
};

class Bridge {
 public:
  explicit Bridge(const BridgeConfig& config);

  // One control tick: the command frames, then (lockstep) the time sync to `sync_time_us`.
  // Speeds in rad/s, one per rotor; negative or NaN are sent as 0.
  void command(std::span<const double> omega_cmd_radps, TxFrames& out);
  // Lockstep convention (docs/dronecan.md): previous_transmission_timestamp_usec carries the
  // simulation time the ESCs advance to, every tick.
  void time_sync(std::uint64_t sync_time_us, TxFrames& out);

  // Real time: GlobalTimeSync as the DSDL defines it (and libuavcan's GlobalTimeSyncMaster
  // sends it): one every time_sync_period_us of the monotonic clock `mono_us`, carrying the
  // time at which the previous one was transmitted (the bus time of its echo, on_own_frame);
  // 0 in the first message, and whenever that time is unknown or the previous message is
  // MAX_BROADCASTING_PERIOD_MS or more old.
  bool real_time_sync_due(std::uint64_t mono_us) const;
  void real_time_sync(std::uint64_t mono_us, TxFrames& out);
  // A frame this bridge sent, seen on the bus (the socket's echo) at bus time `bus_time_us`.
  void on_own_frame(const Frame& frame, std::uint64_t bus_time_us);

  // NodeStatus at node_status_rate_hz on the caller's clock `now_us` (lockstep: simulation
  // time; real time: wall time): due at once, then every period. Health WARNING while an ESC
  // that reported is offline (vendor_specific_status_code: bit i = rotor i offline), else OK;
  // mode as set (INITIALIZATION during discovery, then OPERATIONAL).
  bool node_status_due(std::uint64_t now_us) const { return now_us >= next_node_status_us_; }
  void node_status(std::uint64_t now_us, std::uint32_t uptime_s, TxFrames& out);
  void set_mode(std::uint8_t node_status_mode) { mode_ = node_status_mode; }
  // The caller's clock starts again at 0 (lockstep after discovery: simulation time), one
  // period after the NodeStatus that announced the new mode, so that two never go out closer
  // than MIN_BROADCASTING_PERIOD_MS (2 ms) on the bus, whatever the two clocks. The transfer
  // ids start again too, at kRestartedNodeStatusTid (16; 20 where a receiver would drop 16
  // after the last id sent: after 15 or 17 discovery NodeStatus): how many the wall-clock
  // discovery sent, which follows how long it took, no longer shows in the simulation's frames.
  void restart_node_status();
  static constexpr std::uint8_t kRestartedNodeStatusTid = 16;

  // GetNodeInfo requests of any node to the bridge, answered in arrival order: one answer a
  // call (empty while none waits). Its NodeStatus fields are the bridge's NodeStatus'.
  bool node_info_requested() const { return pending_count_ > 0; }
  void answer_node_info(std::uint32_t uptime_s, TxFrames& out);

  // uavcan.protocol.RestartNode to the ESC of rotor i (a drill's esc_restart fault); its
  // answer counts in RotorLink::restarts_confirmed.
  void request_restart(std::size_t rotor, TxFrames& out);

  // Discovery: a GetNodeInfo request to the ESC of rotor i.
  void request_node_info(std::size_t rotor, TxFrames& out);
  // A frame from the bus, received at now_us.
  void on_frame(const Frame& frame, std::uint64_t now_us);
  // Marks ESCs offline whose Status is older than the timeout at now_us.
  void update(std::uint64_t now_us);

  const RotorLink& rotor(std::size_t i) const { return rotors_[i]; }
  std::size_t rotor_count() const { return rotors_.size(); }
  const BridgeStats& stats() const { return stats_; }
  const RxCounters& rx_counters() const { return rx_.counters(); }
  // Status transfers received so far from every configured ESC: at least `n` each.
  bool every_esc_reported(std::uint64_t n) const;

 private:
  int rotor_of(std::uint8_t node_id) const;

  BridgeConfig cfg_;
  Receiver rx_;
  Transfer transfer_;
  std::vector<RotorLink> rotors_;
  BridgeStats stats_;
  std::uint8_t tid_command_ = 0, tid_sync_ = 0, tid_node_status_ = 0;
  // Spec 4.1: one transfer id counter per transfer descriptor, whose destination is part of
  // it: GetNodeInfo requests count per destination node.
  std::array<std::uint8_t, 128> tid_info_{}, tid_restart_{};
  // Requests to the bridge (from any node), apart from the ESCs' receiver and its counters.
  Receiver rx_requests_;
  struct PendingRequest {
    std::uint8_t source_node_id, transfer_id, priority;
  };
  static constexpr std::size_t kMaxPendingRequests = 8;
  std::array<PendingRequest, kMaxPendingRequests> pending_{};
  std::size_t pending_count_ = 0;
  void on_request(const Frame& frame, std::uint64_t now_us);
  NodeStatus own_status(std::uint32_t uptime_s) const;
  std::uint8_t mode_ = NodeStatus::kModeInitialization;
  std::uint64_t next_node_status_us_ = 0;
  bool sync_sent_ = false;  // real time: a GlobalTimeSync went out before
  std::uint64_t last_sync_mono_us_ = 0;
  std::uint8_t last_sync_tid_ = 0;
  std::uint64_t prev_sync_bus_us_ = 0;  // bus time of the last sync's echo (0: not seen)
};

}  // namespace hil::can
