#include "plant_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/core/motor.hpp"
#include "hil/core/sensor.hpp"
#include "hil/dds/events.hpp"
#include "hil/dds/node_stats.hpp"
#include "hil/plant/bullet_plant.hpp"
#include "hil/plant/motor_wiring.hpp"

namespace hil::plant {

namespace {

using dds::thread_cpu_s;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

template <class A>
void put_state(A& p, A& v, auto& q, A& w, const core::RigidBodyState& s) {
  p = {s.p_W_m.x(), s.p_W_m.y(), s.p_W_m.z()};
  v = {s.v_W_mps.x(), s.v_W_mps.y(), s.v_W_mps.z()};
  q = {s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z()};
  w = {s.omega_B_radps.x(), s.omega_B_radps.y(), s.omega_B_radps.z()};
}

}  // namespace

int run_plant_node(const config::RunConfig& rc, const std::atomic<bool>& stop, std::ostream& log) {
  const config::AirframeFile af = config::load_airframe_file(rc.airframe_path);
  const core::Airframe& airframe = af.airframe;
  const int n = airframe.n_rotors();
  const bool lockstep = rc.time_mode == config::TimeMode::kLockstep;
  // HIL: the virtual ESCs run the motors; the plant flies on the motors' speeds at every
  // physics substep, over the motor wiring (plant/wiring), not on the CAN telemetry.
  const bool hil = rc.wiring == config::Wiring::kHil;

  BulletPlantConfig pc;
  pc.physics_rate_hz = rc.physics_rate_hz;
  pc.ground_height_m = rc.ground_z_m;
  pc.initial_state.p_W_m = rc.p0_W_m;
  pc.initial_state.v_W_mps = rc.v0_W_mps;
  pc.initial_state.q_WB = rc.q0_WB.normalized();
  pc.initial_state.omega_B_radps = rc.omega0_B_radps;
  BulletPlant plant(airframe, pc);

  // SIL: the plant runs the shared motor model itself (HIL: the virtual ESCs do).
  std::vector<core::MotorModel> motors;
  const core::AirframeAnalysis analysis = core::analyze_airframe(airframe, {}, false);
  const Eigen::VectorXd hover = core::expand_to_all(analysis.hover_input.speed_radps, analysis.active, n);
  for (int i = 0; i < n; ++i) {
    const core::MotorConfig mc =
        core::seed000_motor_config(airframe.rotors[static_cast<size_t>(i)], rc.motor_quantization_bits, rc.motor_noise);
    motors.emplace_back(airframe.rotors[static_cast<size_t>(i)], mc);
    motors.back().reset(rc.start_at_hover_speed && analysis.hover_input.defined ? hover[i] : 0.0);
  }
  std::vector<std::mt19937_64> motor_rngs;  // one per motor, seeded as the virtual ESCs' (HIL and SIL share the noise)
  for (int i = 0; i < n; ++i) motor_rngs.emplace_back(core::motor_noise_seed(rc.seed, i));

  core::StateSensorConfig sc;
  sc.sample_rate_hz = rc.sensor_rate_hz;
  sc.delay_ns = static_cast<std::int64_t>(std::llround(rc.sensor_delay_s * 1e9));
  sc.noise_scale = rc.sensor_noise_scale;
  sc.seed = rc.seed * 2;
  core::StateSensor sensor(sc);

  dds::Participant participant(rc.domain_id, "plant");
  dds::Writer<msg::VehicleStatePubSubType> truth_out(participant, dds::topics::kVehicleState, dds::Delivery::kEverySample);
  dds::Writer<msg::StateMeasurementPubSubType> meas_out(participant, dds::topics::kStateMeasurement,
                                                         dds::Delivery::kEverySample);
  std::optional<dds::Writer<msg::EscTelemetryPubSubType>> esc_out;
  std::optional<dds::Reader<msg::EscTelemetryPubSubType>> esc_in;
  std::optional<dds::Reader<msg::RotorCommandPubSubType>> cmd_in;
  if (hil) {
    esc_in.emplace(participant, dds::topics::kEscTelemetry, dds::Delivery::kEverySample);
  } else {
    esc_out.emplace(participant, dds::topics::kEscTelemetry, dds::Delivery::kEverySample);
    cmd_in.emplace(participant, dds::topics::kRotorCommand, dds::Delivery::kEverySample);
  }
  dds::EventPublisher events(participant, "plant");
  dds::Reader<msg::RunEventPubSubType> events_in(participant, dds::topics::kRunEvent, dds::Delivery::kEverySample);
  const std::int64_t dt_ns = static_cast<std::int64_t>(std::llround(1e9 / rc.control_rate_hz));
  const std::int64_t sub_ns = static_cast<std::int64_t>(std::llround(1e9 / rc.physics_rate_hz));
  const int substeps = static_cast<int>(dt_ns / sub_ns);
  std::optional<MotorWiringServer> wiring;
  std::optional<WiredRotors> wired;
  if (hil) {
    wiring.emplace(motor_wiring_name(rc.domain_id), n);
    wired.emplace(n, substeps, 1e-9 * static_cast<double>(sub_ns), core::MotorConfig{}.failure_thrust_half_life_s);
    for (int i = 0; i < n; ++i) wired->reset(i, motors[static_cast<size_t>(i)].effective_speed_radps());
  }

  // Start barrier: the controller (and the recorder) must hear the first sample.
  const int recorders = rc.ground_station ? 1 : 0;
  const auto match_deadline = Clock::now() + 30s;
  // Matching is not symmetric, so each peer says "ready" once it matched us too.
  bool controller_ready = false, recorder_ready = !rc.ground_station, bridge_ready = !hil;
  msg::RunEvent ev;
  auto matched = [&] {
    const bool io = hil ? esc_in->matched_writers() >= 1
                        : esc_out->matched_readers() >= recorders && cmd_in->matched_writers() >= 1;
    if (wiring) wiring->poll(0);
    const bool wired_up = !wiring || wiring->connected_count() == n;
    return io && wired_up && meas_out.matched_readers() >= 1 + recorders && truth_out.matched_readers() >= recorders &&
           events.writer().matched_readers() >= 1 + recorders + (hil ? 1 : 0);
  };
  while (!controller_ready || !recorder_ready || !bridge_ready || !matched()) {
    while (events_in.take(ev)) {
      if (std::string(ev.kind()) != "ready") continue;
      controller_ready |= std::string(ev.node()) == "controller";
      recorder_ready |= std::string(ev.node()) == "ground_station";
      bridge_ready |= std::string(ev.node()) == "can_bridge";
    }
    if (stop || Clock::now() > match_deadline) {
      log << "plant: the controller" << (recorders ? ", the ground station" : "") << (hil ? ", the CAN bridge" : "")
          << " did not appear on DDS domain " << rc.domain_id << " within 30 s";
      if (wiring) log << "; motors wired: " << wiring->connected_count() << " of " << n;
      log << "\n";
      return 3;
    }
    std::this_thread::sleep_for(2ms);
  }

  const auto ticks = static_cast<std::uint32_t>(std::llround(rc.duration_s * rc.control_rate_hz));
  const auto peer_timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rc.peer_timeout_s));
  events.info(0, "start", std::string("plant started: ") + airframe.name + ", " + config::to_string(rc.time_mode) +
                              ", " + std::to_string(rc.duration_s) + " s");

  msg::VehicleState truth;
  msg::StateMeasurement meas;
  msg::EscTelemetry esc;
  msg::RotorCommand cmd;
  esc.rotors().resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) esc.rotors()[static_cast<size_t>(i)].node_id(static_cast<uint8_t>(i));
  std::vector<double> speeds(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) speeds[static_cast<size_t>(i)] = motors[static_cast<size_t>(i)].effective_speed_radps();
  std::vector<double> commanded(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) commanded[static_cast<size_t>(i)] = motors[static_cast<size_t>(i)].state().setpoint_radps;

  int exit_code = 0;
  double cpu_s = 0.0;
  std::uint64_t deadline_misses = 0, late_commands = 0, outage_late_commands = 0, outage_deadline_misses = 0;
  double max_late_s = 0.0;
  std::uint64_t stale_commands = 0, resent = 0;
  const auto wall0 = Clock::now();
  auto next_progress = wall0;

  auto publish_tick = [&](std::uint32_t k, std::int64_t t_ns, const core::RigidBodyState& s) {
    truth.sim_time_ns(static_cast<uint64_t>(t_ns));
    truth.seq(k);
    put_state(truth.p_W_m(), truth.v_W_mps(), truth.q_WB(), truth.omega_B_radps(), s);
    truth_out.write(truth);
    if (hil) return;
    esc.sim_time_ns(static_cast<uint64_t>(t_ns));
    esc.seq(k);
    for (int i = 0; i < n; ++i) {
      auto& r = esc.rotors()[static_cast<size_t>(i)];
      const std::uint32_t flags = core::motor_failure_flags(motors[static_cast<size_t>(i)].state());
      r.omega_radps(motors[static_cast<size_t>(i)].output_speed_radps());
      r.failure_flags(flags);
      r.health(flags & core::esc_flags::kMotorFailed ? msg::HEALTH_CRITICAL : flags ? msg::HEALTH_WARNING : msg::HEALTH_OK);
      r.online(true);
      r.status_age_us(0);
    }
    esc_out->write(esc);
  };

  // Drill faults the plant carries out: sensor faults, and rotor faults in SIL (HIL: the ESCs).
  std::size_t next_fault = 0;
  auto apply_faults = [&](std::int64_t t_ns) {
    const double t_s = 1e-9 * static_cast<double>(t_ns);
    for (; next_fault < rc.faults.size() && rc.faults[next_fault].t_s <= t_s + 1e-12; ++next_fault) {
      const config::Fault& f = rc.faults[next_fault];
      if (f.is_rotor() && !hil) {
        std::string rotors;
        for (int r : f.rotors) {
          config::apply_rotor_fault(f, motors[static_cast<size_t>(r)]);
          rotors += (rotors.empty() ? " rotor " : ",") + std::to_string(r + 1);
        }
        events.warn(static_cast<uint64_t>(t_ns), "fault", config::to_string(f.kind) + rotors);
      }
    }
    bool dropout = false;
    double extra_delay_s = 0.0, noise = rc.sensor_noise_scale;
    for (const config::Fault& f : rc.faults) {
      if (!f.is_sensor() || !f.active_at(t_s)) continue;
      dropout |= f.kind == config::FaultKind::kSensorDropout;
      if (f.kind == config::FaultKind::kSensorDelay) extra_delay_s = f.value;
      if (f.kind == config::FaultKind::kSensorNoise) noise = rc.sensor_noise_scale * f.value;
    }
    if (dropout != sensor.dropout() || noise != sensor.config().noise_scale ||
        std::llround(extra_delay_s * 1e9) != sensor.extra_delay_ns()) {
      events.warn(static_cast<uint64_t>(t_ns), "sensor_fault",
                  "sensor: dropout " + std::string(dropout ? "on" : "off") + ", extra delay " + std::to_string(extra_delay_s) +
                      " s, noise x" + std::to_string(rc.sensor_noise_scale > 0 ? noise / rc.sensor_noise_scale : 0.0));
    }
    sensor.set_dropout(dropout);
    sensor.set_extra_delay_ns(std::llround(extra_delay_s * 1e9));
    sensor.set_noise_scale(noise);
  };
  // HIL: the motors over the tick ending at t_end_ns, from the motor wiring. Lockstep: wait
  // for every wired ESC's substeps up to the tick's end; one that does not deliver within
  // half the peer timeout (frozen) is late, and its rotor coasts until it delivers again; a
  // killed ESC's rotor coasts at once (its connection closed). A restarted ESC is waited
  // for from its first sample on.
  std::uint32_t expected = (n >= 32 ? ~0u : (1u << n) - 1), late = 0;
  std::vector<std::uint32_t> motor_flags(static_cast<size_t>(n), 0);
  const int late_after_ms = static_cast<int>(500 * rc.peer_timeout_s);
  auto drive_wired_rotors = [&](std::int64_t t_end_ns) {
    const auto t_end_us = static_cast<std::uint64_t>(t_end_ns / 1000);
    if (lockstep) {
      for (int i = 0; i < n; ++i) {
        const MotorWiringServer::Rotor& r = wiring->rotor(i);
        const std::uint32_t bit = 1u << i;
        if (!r.connected) expected &= ~bit;
        if (r.connected && r.has_sample) expected |= bit;
      }
      const std::uint32_t missing = wiring->wait_for(t_end_us, late_after_ms, ~expected | late);
      for (int i = 0; i < n; ++i) {
        const std::uint32_t bit = 1u << i;
        const MotorWiringServer::Rotor& r = wiring->rotor(i);
        if ((late & bit) && r.has_sample && r.last.t_end_us >= t_end_us) {
          late &= ~bit;
          events.info(static_cast<uint64_t>(t_end_ns), "motor_wiring", "rotor " + std::to_string(i + 1) + ": its ESC drives the motor again");
        }
        if (missing & bit) {
          late |= bit;
          events.warn(static_cast<uint64_t>(t_end_ns), "motor_wiring",
                      "rotor " + std::to_string(i + 1) + ": no motor sample from its ESC for " + std::to_string(late_after_ms) +
                          " ms: the rotor coasts");
          log << "plant: rotor " << i + 1 << ": no motor sample for " << late_after_ms << " ms at t = " << 1e-9 * static_cast<double>(t_end_ns)
              << " s, coasting\n";
        }
      }
    } else {
      wiring->poll(0);
    }
    wired->tick(*wiring, t_end_us, lockstep);
    // The motors' own faults, as the ESCs carry them out: the same events as SIL.
    for (int i = 0; i < n; ++i) {
      const MotorWiringServer::Rotor& r = wiring->rotor(i);
      if (!r.has_sample || r.last.motor_flags == motor_flags[static_cast<size_t>(i)]) continue;
      const std::uint32_t was = motor_flags[static_cast<size_t>(i)], now = r.last.motor_flags;
      motor_flags[static_cast<size_t>(i)] = now;
      using core::esc_flags::kDegraded, core::esc_flags::kMotorFailed, core::esc_flags::kStuck;
      const config::FaultKind kind = (now & ~was & kMotorFailed) ? config::FaultKind::kRotorFail
                                     : (now & ~was & kStuck)     ? config::FaultKind::kRotorStuck
                                     : (now & ~was & kDegraded)  ? config::FaultKind::kRotorDegrade
                                                                 : config::FaultKind::kRotorRestore;
      events.warn(static_cast<uint64_t>(t_end_ns), "fault", std::string(config::to_string(kind)) + " rotor " + std::to_string(i + 1));
    }
  };
  // SIL, real time: like an ESC, a motor whose command stops for 200 ms goes to zero.
  constexpr std::int64_t kCommandTimeoutNs = 200'000'000;
  std::int64_t last_command_ns = 0;
  std::uint32_t newest_command_seq = 0;
  bool in_outage = false;
  auto drill_outage = [&](double t_s) {
    for (const config::Fault& f : rc.faults) {
      if (f.kind != config::FaultKind::kProcessKill && f.kind != config::FaultKind::kProcessFreeze) continue;
      if (t_s >= f.t_s && (f.duration_s <= 0.0 || t_s < f.t_s + f.duration_s)) return true;
    }
    return false;
  };

  for (std::uint32_t k = 0; k < ticks && !stop; ++k) {
    const double cpu0 = thread_cpu_s();
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * dt_ns;
    if (!rc.faults.empty()) apply_faults(t_ns);
    const core::RigidBodyState s = plant.state();
    sensor.sample(t_ns, s);
    publish_tick(k, t_ns, s);
    meas.sim_time_ns(static_cast<uint64_t>(t_ns));
    meas.seq(k);
    if (const auto m = sensor.latest(t_ns)) {
      meas.valid(true);
      meas.sample_time_ns(static_cast<uint64_t>(m->sample_time_ns));
      put_state(meas.p_W_m(), meas.v_W_mps(), meas.q_WB(), meas.omega_B_radps(), m->state);
    } else {
      meas.valid(false);
    }
    meas_out.write(meas);
    cpu_s += thread_cpu_s() - cpu0;

    if (hil) {
      // HIL: wait for the bridge's telemetry of this tick (lockstep), or take the newest.
      const auto t_wait = Clock::now();
      bool got = !lockstep;
      while (!got && !stop) {
        if (esc_in->wait(100ms)) {
          while (esc_in->take(esc)) got |= esc.seq() == k;
        } else if (Clock::now() - t_wait > peer_timeout) {
          break;
        } else {
          meas_out.write(meas);
          ++resent;
        }
      }
      if (!lockstep) {
        while (esc_in->take(esc)) got = true;
      }
      if (!got && lockstep) {
        if (!stop) {
          events.error(static_cast<uint64_t>(t_ns), "peer_silent",
                       "no ESC telemetry from the CAN bridge for " + std::to_string(rc.peer_timeout_s) + " s");
          log << "plant: CAN bridge silent for " << rc.peer_timeout_s << " s, stopping\n";
          exit_code = 3;
        }
        break;
      }
      drive_wired_rotors(t_ns + dt_ns);
    } else if (lockstep) {
      // Wait for this tick's command; re-send the measurement now and then in case the
      // controller missed it while (re)matching.
      const auto t_wait = Clock::now();
      bool got = false;
      while (!got && !stop) {
        if (cmd_in->wait(100ms)) {
          while (cmd_in->take(cmd)) {
            if (cmd.seq() == k && cmd.omega_cmd_radps().size() == static_cast<size_t>(n)) {
              got = true;
            } else {
              ++stale_commands;
            }
          }
        } else if (Clock::now() - t_wait > peer_timeout) {
          break;
        } else {
          meas_out.write(meas);
          ++resent;
        }
      }
      if (!got) {
        if (!stop) {
          events.error(static_cast<uint64_t>(t_ns), "peer_silent",
                       "no rotor command from the controller for " + std::to_string(rc.peer_timeout_s) + " s");
          log << "plant: controller silent for " << rc.peer_timeout_s << " s at t = " << 1e-9 * static_cast<double>(t_ns)
              << " s, stopping\n";
          exit_code = 3;
        }
        break;
      }
      for (int i = 0; i < n; ++i) commanded[static_cast<size_t>(i)] = cmd.omega_cmd_radps()[static_cast<size_t>(i)];
    } else {
      while (cmd_in->take(cmd)) {
        if (cmd.omega_cmd_radps().size() != static_cast<size_t>(n)) continue;
        for (int i = 0; i < n; ++i) commanded[static_cast<size_t>(i)] = cmd.omega_cmd_radps()[static_cast<size_t>(i)];
        last_command_ns = t_ns;
        newest_command_seq = cmd.seq();
      }
      // The answer to the previous tick's measurement is due by now (one tick of latency),
      // except while the drill has a process down on purpose and until the restarted node
      // answers again: that is the drill's outage, not a missed deadline.
      const bool late_answer = k > 1 && newest_command_seq + 1 < k;
      if (drill_outage(1e-9 * static_cast<double>(t_ns))) in_outage = true;
      if (!late_answer) in_outage = false;
      if (late_answer) ++(in_outage ? outage_late_commands : late_commands);
      if (t_ns - last_command_ns > kCommandTimeoutNs) std::fill(commanded.begin(), commanded.end(), 0.0);
    }

    const double cpu1 = thread_cpu_s();
    if (!hil) {
      for (int i = 0; i < n; ++i) motors[static_cast<size_t>(i)].command(commanded[static_cast<size_t>(i)]);
    }
    for (int sub = 0; sub < substeps; ++sub) {
      for (int i = 0; i < n; ++i) {
        if (hil) {
          speeds[static_cast<size_t>(i)] = wired->speed_radps(sub, i);
        } else {
          auto& m = motors[static_cast<size_t>(i)];
          m.step(1e-9 * static_cast<double>(sub_ns), &motor_rngs[static_cast<size_t>(i)]);
          speeds[static_cast<size_t>(i)] = m.effective_speed_radps();
        }
      }
      plant.set_rotor_speeds(speeds);
      plant.step_ns(sub_ns);
    }
    cpu_s += thread_cpu_s() - cpu1;

    const auto now = Clock::now();
    if (!lockstep) {
      // Real time: tick k is due done by wall0 + (k + 1) dt. A late tick is a deadline miss;
      // the physics still takes its fixed substeps (the plant runs behind, never skips).
      const auto deadline = wall0 + std::chrono::nanoseconds((k + 1) * dt_ns);
      if (now > deadline && (in_outage || drill_outage(1e-9 * static_cast<double>(t_ns)))) {
        ++outage_deadline_misses;  // while the drill restarts a process on purpose (CPU burst)
      } else if (now > deadline) {
        const double late_s = std::chrono::duration<double>(now - deadline).count();
        ++deadline_misses;
        max_late_s = std::max(max_late_s, late_s);
      }
      std::this_thread::sleep_until(deadline);
    }
    if (now >= next_progress) {
      log << "progress sim_s=" << 1e-9 * static_cast<double>(t_ns + dt_ns) << " wall_s="
          << std::chrono::duration<double>(now - wall0).count() << " of " << rc.duration_s << std::endl;
      next_progress = now + (rc.faults.empty() ? 500ms : 50ms);  // drills time process faults by these
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const std::int64_t t_end_ns = static_cast<std::int64_t>(plant.time_ns());
  if (exit_code == 0 && !stop) {
    publish_tick(ticks, t_end_ns, plant.state());  // the final state, at t = duration
    events.info(static_cast<uint64_t>(t_end_ns), "end", "run complete");
  } else {
    events.warn(static_cast<uint64_t>(t_end_ns), "end", stop ? "run stopped by request" : "run aborted");
  }
  truth_out.wait_acknowledged(5s);
  meas_out.wait_acknowledged(5s);
  if (esc_out) esc_out->wait_acknowledged(5s);
  events.writer().wait_acknowledged(5s);

  const double sim_s = 1e-9 * static_cast<double>(t_end_ns);
  nlohmann::json stats;
  stats["sim_s"] = sim_s;
  stats["wall_s"] = wall_s;
  stats["realtime_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
  const double ticks_run = static_cast<double>(t_end_ns) / static_cast<double>(dt_ns);
  stats["ticks"] = ticks_run;
  stats["cpu_us_per_tick"] = ticks_run > 0 ? 1e6 * cpu_s / ticks_run : 0.0;
  stats["stale_commands"] = stale_commands;
  stats["resent_measurements"] = resent;
  stats["on_ground"] = plant.on_ground();
  stats["final_z_m"] = plant.state().p_W_m.z();
  if (!lockstep) {
    stats["deadline_misses"] = deadline_misses;
    stats["deadline_misses_in_drill_outages"] = outage_deadline_misses;
    stats["max_late_ms"] = 1e3 * max_late_s;
    if (!hil) {
      stats["late_commands"] = late_commands;
      stats["late_commands_in_drill_outages"] = outage_late_commands;
    }
  }
  stats["published"] = {{dds::topics::kVehicleState, truth_out.written()}, {dds::topics::kStateMeasurement, meas_out.written()}};
  if (esc_out) stats["published"][dds::topics::kEscTelemetry] = esc_out->written();
  if (wiring) {
    nlohmann::json w = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      const MotorWiringServer::Rotor& r = wiring->rotor(i);
      w.push_back({{"rotor", i + 1}, {"samples", r.samples}, {"connects", r.connects}, {"disconnects", r.disconnects}});
    }
    stats["motor_wiring"] = w;
    stats["motor_wiring_bad_messages"] = wiring->bad_messages();
  }
  stats["exit_code"] = exit_code;
  std::ofstream(rc.run_dir + "/plant_stats.json") << stats.dump(2) << "\n";
  log << "plant: " << sim_s << " s simulated in " << wall_s << " s wall, exit " << exit_code << std::endl;
  return exit_code;
}

}  // namespace hil::plant
