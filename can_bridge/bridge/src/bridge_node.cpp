#include "hil/can/bridge_node.hpp"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>
#include <vector>

#include "CanFramesPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "hil/can/bridge.hpp"
#include "hil/can/bus_monitor.hpp"
#include "hil/can/can_fault_link.hpp"
#include "hil/can/frame_recorder.hpp"
#include "hil/can/socketcan.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/dds/events.hpp"
#include "hil/dds/node_stats.hpp"

namespace hil::can {

namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
}  // namespace

int run_bridge_node(const config::RunConfig& rc, const std::atomic<bool>& stop, std::ostream& log) {
  const config::AirframeFile af = config::load_airframe_file(rc.airframe_path);
  const int n = af.airframe.n_rotors();
  const bool lockstep = rc.time_mode == config::TimeMode::kLockstep;
  BridgeConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(rc.bridge_node_id);
  for (int i = 0; i < n; ++i) {
    cfg.esc_node_ids.push_back(static_cast<std::uint8_t>(rc.esc_node_id_base + i));
    cfg.max_speed_radps.push_back(af.airframe.rotors[static_cast<size_t>(i)].max_speed_radps);
  }
  cfg.raw_command = rc.raw_command;
  Bridge bridge(cfg);
  // Its own frames come back (in bus order, with the kernel's stamp): the log records every
  // frame once, as the bus carried it, and the real-time time sync learns when it went out.
  SocketCanOptions bus_options;
  bus_options.receive_own_messages = true;
  SocketCan bus(rc.can_iface, bus_options);
  BusMonitor monitor(cfg.node_id, cfg.esc_node_ids);

  dds::Participant participant(rc.domain_id, "can_bridge");
  dds::Reader<msg::RotorCommandPubSubType> cmd_in(participant, dds::topics::kRotorCommand, dds::Delivery::kEverySample);
  dds::Writer<msg::EscTelemetryPubSubType> tel_out(participant, dds::topics::kEscTelemetry, dds::Delivery::kEverySample);
  dds::Writer<msg::CanFrameBatchPubSubType> frames_out(participant, dds::topics::kCanFrames, dds::Delivery::kEverySample);
  dds::Reader<msg::RunEventPubSubType> events_in(participant, dds::topics::kRunEvent, dds::Delivery::kEverySample);
  dds::EventPublisher events(participant, "can_bridge");

  const auto t0 = Clock::now();
  auto wall_us = [&] { return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t0).count()); };
  // The bus into the run log (docs/dronecan.md "Recording"): batches wait in the recorder
  // until the recorder has matched (the first command; DDS would drop them before), then go
  // out as soon as they are full and at the end of every tick.
  FrameRecorder recorder;
  msg::CanFrameBatch batch;
  std::uint32_t batch_seq = 0;
  std::uint64_t frames_write_failed = 0;
  bool recording = false;
  std::vector<Frame> chunk;
  chunk.reserve(FrameRecorder::kBatchFrames);
  auto frames_not_recorded = [&] {
    return frames_write_failed + recorder.frames_dropped() + bus.counters().rx_dropped;
  };
  auto publish_frames = [&](const std::vector<Frame>& frames, std::uint64_t t_us) {
    batch.frames().resize(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      msg::CanFrame& c = batch.frames()[k];
      c.timestamp_us(frames[k].timestamp_us);
      c.id(frames[k].id);
      c.len(frames[k].len);
      std::array<uint8_t, 8> d{};
      std::memcpy(d.data(), frames[k].data, 8);
      c.data(d);
      c.tx(frames[k].own);  // the bridge's own frames, seen as their echo
      c.extended(frames[k].extended);
    }
    batch.sim_time_ns(t_us * 1000);
    batch.seq(batch_seq++);
    batch.frames_not_recorded(frames_not_recorded());
    if (!frames_out.write(batch)) frames_write_failed += frames.size();
  };
  auto publish_full_batches = [&](std::uint64_t t_us) {
    while (recording && recorder.pop_full(chunk)) publish_frames(chunk, t_us);
  };
  // Drill CAN faults (docs/drills.md) between the codec and the socket, decided per frame
  // from the seed (hil/can/can_fault_link.hpp). They act on command and ESC traffic; the
  // lockstep GlobalTimeSync is the simulation's clock, not payload, and is exempt.
  CanFaultLink faults(rc.seed, cfg.esc_node_ids);
  auto update_can_faults = [&](double t_s) {
    CanFaultRates c;
    for (const config::Fault& f : rc.faults) {
      if (!f.is_bridge() || !f.active_at(t_s)) continue;
      if (f.kind == config::FaultKind::kCanLoss) c.loss = f.value;
      if (f.kind == config::FaultKind::kCanCorrupt) c.corruption = f.value;
      if (f.kind == config::FaultKind::kCanLatency) c.latency_s = f.value;
    }
    if (c != faults.rates()) {
      events.warn(static_cast<std::uint64_t>(t_s * 1e9), "can_fault",
                  "CAN faults: loss " + std::to_string(c.loss) + ", corruption " + std::to_string(c.corruption) + ", latency " +
                      std::to_string(c.latency_s) + " s");
    }
    faults.set_rates(c);
  };
  // Sent frames are recorded when their echo comes back (pump), in bus order.
  auto send_all = [&](const TxFrames& frames) {
    for (const Frame& f : frames.view()) bus.send(f);
  };
  auto pump = [&](int timeout_ms, std::uint64_t stamp_us) {
    Frame f;
    bool any = false;
    while (bus.receive(f, any ? 0 : timeout_ms)) {
      any = true;
      recorder.record(f);
      if (!f.extended) {  // not DroneCAN
        monitor.on_standard_frame(f.len);
        continue;
      }
      monitor.on_frame(f, f.own);
      if (f.own) {
        bridge.on_own_frame(f, f.timestamp_us);
        continue;
      }
      if (faults.receive(f)) bridge.on_frame(f, stamp_us);
    }
    publish_full_batches(stamp_us);
    return any;
  };
  // NodeStatus of the bridge itself, at 1 Hz on the run's clock.
  auto send_node_status = [&](std::uint64_t clock_us, std::uint32_t uptime_s) {
    if (!bridge.node_status_due(clock_us)) return;
    TxFrames ns;
    bridge.node_status(clock_us, uptime_s, ns);
    send_all(ns);
  };

  // Discovery: every ESC must answer GetNodeInfo before the run starts.
  const auto discovery_deadline = Clock::now() + 30s;
  bridge.set_mode(NodeStatus::kModeInitialization);
  // A request to each ESC that has not answered yet, every 200 ms (the socket wakes up for
  // the echo of every frame sent, so the pace is the clock's, not the receive timeout's).
  auto next_request = Clock::now();
  while (!stop) {
    // Lockstep: simulation time has not started (uptime 0); real time: wall time.
    send_node_status(wall_us(), lockstep ? 0 : static_cast<std::uint32_t>(wall_us() / 1'000'000));
    bool all = true;
    for (int i = 0; i < n; ++i) all = all && bridge.rotor(static_cast<size_t>(i)).node_info;
    if (all) break;
    if (Clock::now() >= next_request) {
      next_request = Clock::now() + 200ms;
      for (int i = 0; i < n; ++i) {
        if (bridge.rotor(static_cast<size_t>(i)).node_info) continue;
        TxFrames req;
        bridge.request_node_info(static_cast<size_t>(i), req);
        send_all(req);
      }
    }
    if (Clock::now() > discovery_deadline) {
      log << "can bridge: not every ESC answered GetNodeInfo on " << rc.can_iface << " within 30 s\n";
      return 3;
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_request - Clock::now()).count();
    pump(static_cast<int>(std::clamp<long long>(wait, 1, 200)), 0);
  }
  // The discovery's frames stay in the recorder until the run log's recorder has matched.
  bridge.set_mode(NodeStatus::kModeOperational);
  if (lockstep) bridge.restart_node_status_clock();  // from here on simulation time
  log << "can bridge: " << n << " ESCs found on " << rc.can_iface << std::endl;

  msg::RotorCommand cmd;
  msg::EscTelemetry tel;
  msg::RunEvent ev;
  tel.rotors().resize(static_cast<size_t>(n));
  std::vector<double> w(static_cast<size_t>(n), 0.0);
  const std::uint64_t dt_us = static_cast<std::uint64_t>(std::llround(1e6 / rc.control_rate_hz));
  const std::uint64_t status_period_us = static_cast<std::uint64_t>(std::llround(1e6 / rc.esc_status_rate_hz));
  std::vector<std::uint64_t> next_due_us(static_cast<size_t>(n), 0);
  std::vector<bool> late(static_cast<size_t>(n), false);
  std::vector<std::uint64_t> wanted(static_cast<size_t>(n), 0);  // per tick; sized once (no allocation in the loop)
  std::vector<bool> due(static_cast<size_t>(n), false);
  // An ESC sends its Status at the multiples of the Status period (virtual_esc.cpp).
  auto next_on_grid = [&](std::uint64_t t_us) { return (t_us / status_period_us + 1) * status_period_us; };
  std::vector<std::uint64_t> late_count(static_cast<size_t>(n), 0);
  const auto peer_timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rc.peer_timeout_s));
  auto last_command = Clock::now();
  auto last_ready = Clock::time_point{};
  bool commanded = false, ended = false;
  std::uint32_t last_seq = 0;
  int exit_code = 0;
  std::uint64_t sim_end_us = 0, late_status = 0;
  std::vector<double> bus_latency_us;  // command frames out -> every due Status back (wall)
  bus_latency_us.reserve(1 << 16);

  // The telemetry as of t_us on the bridge's clock, stamped with stamp_us on the plant's (one
  // source clock for every node: lockstep, both are simulation time; real time, the stamp is
  // the plant time of the command just answered).
  auto publish_telemetry = [&](std::uint32_t seq, std::uint64_t t_us, std::uint64_t stamp_us) {
    tel.sim_time_ns(stamp_us * 1000);
    tel.seq(seq);
    for (int i = 0; i < n; ++i) {
      const RotorLink& l = bridge.rotor(static_cast<size_t>(i));
      auto& r = tel.rotors()[static_cast<size_t>(i)];
      r.node_id(cfg.esc_node_ids[static_cast<size_t>(i)]);
      r.omega_radps(l.omega_radps);
      r.failure_flags(l.failure_flags);
      r.health(static_cast<msg::Health>(std::min<int>(l.health, 3)));
      r.error_count(l.error_count);
      const std::uint64_t age = l.seen && t_us >= l.last_status_us ? t_us - l.last_status_us : 0xFFFFFFFFu;
      r.status_age_us(static_cast<std::uint32_t>(std::min<std::uint64_t>(age, 0xFFFFFFFFu)));
      r.online(l.online);
      r.voltage_V(l.voltage_v);
      r.current_A(l.current_a);
      r.temperature_K(l.temperature_k);
      r.power_rating_pct(l.power_rating_pct);
    }
    tel_out.write(tel);
    // The tick's frames: the full batches, then the rest (possibly none) as its last batch.
    publish_full_batches(stamp_us);
    recorder.pop_current(chunk);
    publish_frames(chunk, stamp_us);
  };

  while (!stop && !ended) {
    if (!commanded && Clock::now() - last_ready > 100ms && cmd_in.matched_writers() > 0 && tel_out.matched_readers() > 0) {
      events.info(0, "ready", "can bridge matched and every ESC answered");
      last_ready = Clock::now();
    }
    while (events_in.take(ev)) ended |= std::string(ev.kind()) == "end";
    if (!lockstep) {
      // Real time: NodeStatus on wall time, and GlobalTimeSync as the DSDL defines it.
      send_node_status(wall_us(), static_cast<std::uint32_t>(wall_us() / 1'000'000));
      if (bridge.real_time_sync_due(wall_us())) {
        TxFrames sync;
        bridge.real_time_sync(wall_us(), sync);
        send_all(sync);
      }
    }
    if (!cmd_in.wait(lockstep ? 50ms : 1ms)) {
      if (!lockstep) pump(0, wall_us());
      if (commanded && Clock::now() - last_command > peer_timeout && !ended) {
        events.error(sim_end_us * 1000, "peer_silent", "no rotor command for " + std::to_string(rc.peer_timeout_s) + " s");
        exit_code = 3;
        break;
      }
      continue;
    }
    while (cmd_in.take(cmd)) {
      // Lockstep: one tick per command; a repeated answer to the same tick is ignored.
      if (lockstep && commanded && cmd.seq() == last_seq) continue;
      last_seq = cmd.seq();
      if (!commanded && lockstep) monitor.reset_vehicle();  // the vehicle's traffic per simulated second
      commanded = true;
      recording = true;  // the plant starts only once the recorder matched
      last_command = Clock::now();
      for (int i = 0; i < n && i < static_cast<int>(cmd.omega_cmd_radps().size()); ++i) w[static_cast<size_t>(i)] = cmd.omega_cmd_radps()[static_cast<size_t>(i)];
      TxFrames frames;
      const auto t_sent = Clock::now();
      const std::uint64_t cmd_time_us = cmd.sim_time_ns() / 1000;  // the plant's clock
      const std::uint64_t t_now_us = lockstep ? cmd_time_us : wall_us();
      if (!rc.faults.empty()) update_can_faults(1e-6 * static_cast<double>(t_now_us));
      bridge.command(w, frames);
      faults.send(frames.view(), t_now_us, bus);
      faults.release_due(t_now_us, bus);
      if (!lockstep) {
        pump(0, wall_us());
        bridge.update(wall_us());
        publish_telemetry(cmd.seq(), wall_us(), cmd_time_us);
        continue;
      }
      // Lockstep: carry the end of the tick to the ESCs, then wait for every Status due by then.
      const std::uint64_t t_end_us = cmd_time_us + dt_us;
      bridge.time_sync(t_end_us, frames);
      send_all(frames);
      send_node_status(t_now_us, static_cast<std::uint32_t>(t_now_us / 1'000'000));
      bool any_due = false;
      for (int i = 0; i < n; ++i) {
        const RotorLink& l = bridge.rotor(static_cast<size_t>(i));
        // Wait for a Status that is due, unless the ESC already went silent (offline), or
        // missed its last one (late: waited for again once it reports).
        // A late ESC that reports again (e.g. restarted) is due on the Status grid from there.
        if (late[static_cast<size_t>(i)] && l.status_count > late_count[static_cast<size_t>(i)]) {
          late[static_cast<size_t>(i)] = false;
          next_due_us[static_cast<size_t>(i)] = next_on_grid(t_end_us);
        }
        const bool lost = (l.seen && !l.online) || late[static_cast<size_t>(i)];
        const std::uint64_t heard = l.status_count + faults.status_lost(static_cast<size_t>(i));
        due[static_cast<size_t>(i)] = t_end_us >= next_due_us[static_cast<size_t>(i)] && !lost;
        wanted[static_cast<size_t>(i)] = due[static_cast<size_t>(i)] ? heard + 1 : heard;
        any_due |= due[static_cast<size_t>(i)];
      }
      // Half the peer timeout: a late ESC is reported (late_status) before the plant gives up.
      const auto deadline = Clock::now() + peer_timeout / 2;
      while (true) {
        bool all = true;
        for (int i = 0; i < n; ++i) {
          all = all && bridge.rotor(static_cast<size_t>(i)).status_count + faults.status_lost(static_cast<size_t>(i)) >= wanted[static_cast<size_t>(i)];
        }
        if (all || Clock::now() > deadline || stop) break;
        pump(20, t_end_us);
      }
      if (any_due) bus_latency_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t_sent).count());
      for (int i = 0; i < n; ++i) {
        if (!due[static_cast<size_t>(i)]) continue;
        const RotorLink& l = bridge.rotor(static_cast<size_t>(i));
        if (l.status_count + faults.status_lost(static_cast<size_t>(i)) >= wanted[static_cast<size_t>(i)]) {
          next_due_us[static_cast<size_t>(i)] = next_on_grid(t_end_us);
        } else {
          ++late_status;
          late[static_cast<size_t>(i)] = true;
          late_count[static_cast<size_t>(i)] = l.status_count;
          log << "can bridge: ESC of rotor " << i + 1 << " missed its Status at t = " << 1e-6 * static_cast<double>(t_end_us)
              << " s; not waiting for it until it reports again" << std::endl;
        }
      }
      pump(0, t_end_us);  // StatusExtended / NodeStatus that came along
      bridge.update(t_end_us);
      sim_end_us = t_end_us;
      publish_telemetry(cmd.seq(), t_end_us, t_end_us);
    }
  }
  // The last frames (echoes of the last tick) and the final count of what the log lacks.
  pump(0, sim_end_us);
  if (recording) {
    publish_full_batches(sim_end_us);
    recorder.pop_current(chunk);
    publish_frames(chunk, sim_end_us);
  }
  const std::uint64_t not_recorded = frames_not_recorded() + (recording ? 0 : recorder.frames_recorded());
  if (not_recorded > 0) {
    events.warn(sim_end_us * 1000, "can_frames_not_recorded",
                std::to_string(not_recorded) + " CAN frames are missing from the run log (failed DDS writes " +
                    std::to_string(frames_write_failed) + ", socket overruns " + std::to_string(bus.counters().rx_dropped) +
                    ", recorder queue full " + std::to_string(recorder.frames_dropped()) + ")");
  }
  tel_out.wait_acknowledged(5s);
  frames_out.wait_acknowledged(5s);
  events.writer().wait_acknowledged(5s);

  // Bus load (docs/dronecan.md "Bus load"), as a fraction of a 1 Mbit/s classic CAN bus:
  // every frame on the bus per wall second the bridge watched it, and the vehicle's own
  // traffic per simulated second (lockstep: from the first tick; real time: wall time).
  const double wall_s = 1e-6 * static_cast<double>(wall_us());
  const double sim_s = lockstep ? 1e-6 * static_cast<double>(sim_end_us) : wall_s;
  const BridgeStats& s = bridge.stats();
  nlohmann::json j;
  j["iface"] = rc.can_iface;
  j["sim_s"] = sim_s;
  j["wall_s"] = wall_s;
  j["vehicle_bus_load_per_sim_s"] = sim_s > 0 ? monitor.vehicle().load_fraction(sim_s) : 0.0;
  j["vehicle_frames"] = monitor.vehicle().frames();
  j["vehicle_frames_per_sim_s"] = sim_s > 0 ? static_cast<double>(monitor.vehicle().frames()) / sim_s : 0.0;
  j["bus_load_per_wall_s"] = wall_s > 0 ? monitor.bus().load_fraction(wall_s) : 0.0;
  j["bus_frames"] = monitor.bus().frames();
  j["bus_frames_per_wall_s"] = wall_s > 0 ? static_cast<double>(monitor.bus().frames()) / wall_s : 0.0;
  j["bus_foreign_frames"] = monitor.foreign_frames();
  j["tx_frames"] = s.tx_frames;
  j["rx_frames"] = s.rx_frames;
  j["command_frames_per_s"] = sim_s > 0 ? static_cast<double>(s.tx_command_frames) / sim_s : 0.0;
  j["status_per_s"] = sim_s > 0 ? static_cast<double>(s.rx_status) / sim_s : 0.0;
  j["node_status_frames"] = s.tx_node_status;
  j["foreign_frames"] = s.foreign_frames;
  j["rx_errors"] = bridge.rx_counters().errors();
  j["rx_ignored"] = bridge.rx_counters().ignored();
  j["rx_bad_crc"] = bridge.rx_counters().bad_crc;
  j["socket_rx_dropped"] = bus.counters().rx_dropped;
  j["socket_tx_failed"] = bus.counters().tx_errors + bus.counters().would_block;
  j["frames_recorded"] = recorder.frames_recorded();
  j["frames_not_recorded"] = not_recorded;
  j["frame_stamps_raised"] = recorder.stamps_raised();
  j["late_status"] = late_status;
  j["injected_lost_frames"] = faults.counters().lost_frames;
  j["injected_corrupted_frames"] = faults.counters().corrupted_frames;
  j["injected_delayed_frames"] = faults.counters().delayed_frames;
  j["command_to_telemetry_us_p50"] = dds::percentile(bus_latency_us, 0.5);
  j["command_to_telemetry_us_p99"] = dds::percentile(bus_latency_us, 0.99);
  std::ofstream(rc.run_dir + "/bridge_stats.json") << j.dump(2) << "\n";
  log << "can bridge: vehicle bus load " << 100 * j["vehicle_bus_load_per_sim_s"].get<double>()
      << " % per simulated second, bus " << 100 * j["bus_load_per_wall_s"].get<double>() << " % per wall second, "
      << not_recorded << " frames not recorded, exit " << exit_code << std::endl;
  return exit_code;
}

}  // namespace hil::can
