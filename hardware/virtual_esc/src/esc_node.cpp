#include "hil/virtual_esc/esc_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "hil/can/socketcan.hpp"
#include "hil/virtual_esc/virtual_esc.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"
#include "hil/plant/motor_wiring.hpp"

namespace hil::can {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

int run_esc_node(const config::RunConfig& rc, int rotor_index, bool restarted, const std::atomic<bool>& stop, std::ostream& log) {
  const config::AirframeFile af = config::load_airframe_file(rc.airframe_path);
  const core::Airframe& airframe = af.airframe;
  if (rotor_index < 0 || rotor_index >= airframe.n_rotors()) {
    log << "hil-virtual-esc: --rotor " << rotor_index << ": " << airframe.name << " has rotors 0 to "
        << airframe.n_rotors() - 1 << "\n";
    return 2;
  }
  const core::Rotor& rotor = airframe.rotors[static_cast<size_t>(rotor_index)];
  VirtualEscConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(rc.esc_node_id_base + rotor_index);
  cfg.esc_index = static_cast<std::uint8_t>(rotor_index);
  cfg.status_rate_hz = rc.esc_status_rate_hz;
  cfg.physics_rate_hz = rc.physics_rate_hz;
  cfg.lockstep = rc.time_mode == config::TimeMode::kLockstep;  // real time: a GlobalTimeSync is no clock
  VirtualEsc esc(rotor, core::seed000_motor_config(rotor, rc.motor_quantization_bits, rc.motor_noise), cfg,
                 core::motor_noise_seed(rc.seed, rotor_index));
  if (restarted) esc.join_at_first_sync();
  if (rc.start_at_hover_speed && !restarted) {
    const core::AirframeAnalysis a = core::analyze_airframe(airframe, {}, false);
    if (a.hover_input.defined) esc.motor().reset(core::expand_to_all(a.hover_input.speed_radps, a.active, airframe.n_rotors())[rotor_index]);
  }

  // Only the bridge's frames concern an ESC: filtering in the kernel spares a wake-up for
  // every Status the other ESCs send (the 7-bit source node id is the id's low bits).
  SocketCanOptions options;
  options.filters.push_back(Filter{static_cast<std::uint32_t>(rc.bridge_node_id), 0x7Fu, true});
  SocketCan bus(rc.can_iface, options);
  const bool lockstep = rc.time_mode == config::TimeMode::kLockstep;
  const auto t0 = Clock::now();
  auto now_us = [&] { return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t0).count()); };
  // Users read rotors 1-based (rotor 1 = index 0), as the drill files and the report do.
  const std::string me = "virtual ESC of rotor " + std::to_string(rotor_index + 1);
  log << me << ": node " << int(cfg.node_id) << " on " << rc.can_iface << ", "
      << (lockstep ? "lockstep" : "real time") << std::endl;
  // The motor's wires to the plant (plant/wiring): the propeller's speed at every substep.
  plant::MotorWiringClient wiring(plant::motor_wiring_name(rc.domain_id), rotor_index);
  auto last_connect_try = Clock::time_point{};
  std::uint64_t wiring_t_us = 0;
  bool wiring_sent_once = false;

  // Drill faults of this rotor, carried out by the ESC when the motor's time reaches them.
  std::size_t faults_logged = 0;
  for (const config::Fault& f : rc.faults) {
    if (!f.is_rotor() || std::find(f.rotors.begin(), f.rotors.end(), rotor_index) == f.rotors.end()) continue;
    using K = ScheduledMotorFault::Kind;
    const K kind = f.kind == config::FaultKind::kRotorFail      ? K::kFail
                   : f.kind == config::FaultKind::kRotorDegrade ? K::kDegrade
                   : f.kind == config::FaultKind::kRotorStuck   ? K::kStuck
                                                                : K::kRestore;
    if (!esc.schedule({static_cast<std::uint64_t>(std::llround(f.t_s * 1e6)), kind, f.value})) {
      log << me << ": more rotor faults than an ESC holds (16), or out of time order: " << config::to_string(f.kind) << " at "
          << f.t_s << " s not scheduled\n";
      return 2;
    }
  }
  // Lockstep without a GlobalTimeSync for 3/4 of the peer timeout (longer than the bridge
  // ever waits for a late ESC, shorter than the plant waits for the bridge): the bridge is
  // gone, and the ESC runs on its own clock from the last synchronised time, so
  // its 200 ms command timeout still acts.
  const auto kSyncLost = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(0.75 * rc.peer_timeout_s));
  auto last_sync_wall = Clock::now();
  std::uint64_t last_sync_us = 0, own_clock_from_us = 0;
  bool own_clock = false;
  auto own_clock_since = Clock::now();

  Frame frame;
  std::uint64_t tx_failed = 0, command_timeouts = 0;
  bool timed_out = false;
  while (!stop) {
    const bool got = bus.receive(frame, lockstep ? 100 : 1);
    if (got && frame.extended) esc.on_frame(frame, lockstep && !own_clock ? esc.time_us() : now_us());
    if (lockstep && esc.last_sync_us() != last_sync_us) {
      last_sync_us = esc.last_sync_us();
      last_sync_wall = Clock::now();
      if (own_clock) log << me << ": time sync is back" << std::endl;
      own_clock = false;
    } else if (lockstep && !own_clock && last_sync_us > 0 && Clock::now() - last_sync_wall > kSyncLost) {
      own_clock = true;
      own_clock_since = Clock::now();
      own_clock_from_us = esc.time_us();
      log << me << ": no time sync for " << 0.75 * rc.peer_timeout_s << " s at t = " << 1e-6 * static_cast<double>(own_clock_from_us)
          << " s: running on its own clock" << std::endl;
    }
    if (!lockstep) esc.advance_to(now_us());
    if (own_clock) {
      esc.advance_to(own_clock_from_us + static_cast<std::uint64_t>(
                                             std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - own_clock_since).count()));
    }
    for (; faults_logged < esc.faults_applied(); ++faults_logged) {
      static constexpr const char* kNames[] = {"rotor_fail", "rotor_degrade", "rotor_stuck", "rotor_restore"};
      log << me << ": " << kNames[static_cast<int>(esc.fault(faults_logged).kind)] << " at t = "
          << 1e-6 * static_cast<double>(esc.fault(faults_logged).t_us) << " s" << std::endl;
    }
    const bool now_timed_out = (esc.status_flags() & esc_flags::kCommandTimeout) != 0;
    if (now_timed_out && !timed_out) {
      ++command_timeouts;
      log << me << ": no command for 200 ms at t = " << 1e-6 * static_cast<double>(esc.time_us())
          << " s: output zeroed" << std::endl;
    }
    timed_out = now_timed_out;
    for (const Frame& f : esc.outgoing()) tx_failed += bus.send(f) ? 0 : 1;
    esc.clear_outgoing();
    if (!wiring.connected() && Clock::now() - last_connect_try > std::chrono::milliseconds(100)) {
      last_connect_try = Clock::now();
      if (wiring.connect()) log << me << ": motor wired to the plant" << std::endl;
    }
    // Each time the motor's clock moved (lockstep: once per GlobalTimeSync), what it did.
    if (wiring.connected() && (esc.time_us() != wiring_t_us || !wiring_sent_once)) {
      plant::MotorWiringSample sample;
      const std::span<const double> sub = esc.motor_substeps();
      sample.count = static_cast<std::uint8_t>(std::min<std::size_t>(sub.size(), plant::MotorWiringSample::kMaxSubsteps));
      std::copy(sub.end() - sample.count, sub.end(), sample.effective_speed_radps.begin());
      sample.t_end_us = esc.time_us();
      sample.motor_flags = core::motor_failure_flags(esc.motor().state());
      if (wiring.send(sample)) {
        wiring_t_us = esc.time_us();
        wiring_sent_once = true;
      }
    }
    esc.clear_motor_substeps();
  }
  nlohmann::json stats;
  stats["rotor"] = rotor_index + 1;
  stats["node_id"] = cfg.node_id;
  stats["sim_time_s"] = 1e-6 * static_cast<double>(esc.time_us());
  stats["error_count"] = esc.error_count();  // what esc.Status.error_count reports
  stats["rx_errors"] = esc.rx_counters().errors();
  stats["rx_ignored"] = esc.rx_counters().ignored();  // for other nodes, other types: not errors
  stats["rx_bad_crc"] = esc.rx_counters().bad_crc;
  stats["invalid_commands"] = esc.invalid_commands();
  stats["tx_failed"] = tx_failed;
  stats["command_timeouts"] = command_timeouts;
  stats["motor_mode"] = core::to_string(esc.motor().state().mode);
  stats["wiring_send_failures"] = wiring.send_failures();
  stats["wiring_substeps_lost"] = esc.motor_substeps_lost();
  std::ofstream(rc.run_dir + "/esc" + std::to_string(rotor_index + 1) + "_stats.json") << stats.dump(2) << "\n";
  return 0;
}

}  // namespace hil::can
