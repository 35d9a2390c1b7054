#include "hil/controller/controller_node.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <numeric>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>
#include <vector>

#include "ControllerStatusPubSubTypes.h"
#include "EscTelemetryPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "StateMeasurementPubSubTypes.h"
#include "hil/config/airframe_file.hpp"
#include "hil/core/controller.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/dds/events.hpp"
#include "hil/dds/node_stats.hpp"

namespace hil::controller {

namespace {

using dds::percentile;
using dds::thread_cpu_s;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

core::MeasuredState to_state(const msg::StateMeasurement& m) {
  core::MeasuredState x;
  x.p_W_m = Eigen::Vector3d(m.p_W_m().data());
  x.v_W_mps = Eigen::Vector3d(m.v_W_mps().data());
  x.R_WB = Eigen::Quaterniond(m.q_WB()[0], m.q_WB()[1], m.q_WB()[2], m.q_WB()[3]).normalized().toRotationMatrix();
  x.omega_B_radps = Eigen::Vector3d(m.omega_B_radps().data());
  return x;
}

std::string mask_text(std::uint32_t mask) {
  std::string s;
  for (int i = 0; i < 32; ++i) {
    if ((mask >> i) & 1u) s += (s.empty() ? "" : ",") + std::to_string(i + 1);
  }
  return s.empty() ? "none" : s;
}

template <class A>
void put3(A& a, const Eigen::Vector3d& v) {
  a = {v.x(), v.y(), v.z()};
}

}  // namespace

int run_controller_node(const config::RunConfig& rc, const std::atomic<bool>& stop, std::ostream& log) {
  const config::AirframeFile af = config::load_airframe_file(rc.airframe_path);
  const core::Airframe& airframe = af.airframe;
  const core::FailsafeConfig failsafe_cfg = config::failsafe_for(af.failsafe, rc);
  core::FailsafeController controller(airframe, af.controller, failsafe_cfg);
  const core::AirframeAnalysis analysis = core::analyze_airframe(airframe, {}, false);
  const int n = airframe.n_rotors();

  dds::Participant participant(rc.domain_id, "controller");
  dds::Reader<msg::StateMeasurementPubSubType> measurements(participant, dds::topics::kStateMeasurement,
                                                             dds::Delivery::kEverySample);
  dds::Reader<msg::EscTelemetryPubSubType> telemetry_in(participant, dds::topics::kEscTelemetry, dds::Delivery::kEverySample);
  dds::Reader<msg::RunEventPubSubType> events_in(participant, dds::topics::kRunEvent, dds::Delivery::kEverySample);
  dds::Writer<msg::RotorCommandPubSubType> commands(participant, dds::topics::kRotorCommand, dds::Delivery::kEverySample);
  dds::Writer<msg::ControllerStatusPubSubType> status(participant, dds::topics::kControllerStatus,
                                                       dds::Delivery::kEverySample);
  dds::EventPublisher events(participant, "controller");

  core::ControllerReference ref;
  ref.p_W_m = rc.p_ref_W_m;
  ref.R_WR = rc.q_ref_WR.normalized().toRotationMatrix();
  const double dt_s = 1.0 / rc.control_rate_hz;
  const auto peer_timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rc.peer_timeout_s));

  // Do not answer a measurement before every taker of the answer can hear it: the plant
  // (SIL) or the CAN bridge (HIL), and the recorder. An answer lost to a reader that had not
  // matched yet is never sent again (each measurement is answered once): the run would stall.
  const int command_readers = 1 + (rc.ground_station ? 1 : 0);
  const char* taker = rc.wiring == config::Wiring::kHil ? "CAN bridge" : "plant";
  const auto match_deadline = Clock::now() + 30s;
  while (commands.matched_readers() < command_readers || measurements.matched_writers() < 1) {
    if (stop || Clock::now() > match_deadline) {
      log << "controller: the " << taker << (rc.ground_station ? " and the ground station" : "")
          << " did not match the rotor command topic within 30 s (" << commands.matched_readers() << " of " << command_readers
          << " readers)\n";
      return 3;
    }
    std::this_thread::sleep_for(2ms);
  }
  log << "controller: " << airframe.name << ", law "
      << (controller.active().full_pose_capable() ? "full pose (fallback static hover)" : "static hover") << ", d* = ["
      << controller.active().d_star_B().transpose() << "], on a rotor loss stop the opposite rotor: "
      << core::to_string(failsafe_cfg.stop_opposite) << "\n";

  msg::StateMeasurement m;
  msg::RotorCommand cmd;
  msg::ControllerStatus st;
  msg::RunEvent ev;
  msg::EscTelemetry tel;
  std::vector<core::RotorReport> reports;
  reports.reserve(static_cast<size_t>(n));
  std::uint64_t tel_time_ns = 0;
  bool tel_live = true;  // false after a wait for telemetry timed out (bridge gone)
  const bool lockstep = rc.time_mode == config::TimeMode::kLockstep;
  const auto tel_wait = std::min(std::chrono::duration_cast<Clock::duration>(peer_timeout / 4), std::chrono::duration_cast<Clock::duration>(500ms));
  auto take_telemetry = [&] {
    bool got = false;
    while (telemetry_in.take(tel)) {
      if (tel.rotors().size() != static_cast<size_t>(n)) continue;
      got = true;
      tel_time_ns = tel.sim_time_ns();
      reports.resize(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        const auto& r = tel.rotors()[static_cast<size_t>(i)];
        reports[static_cast<size_t>(i)] = {r.omega_radps(), r.failure_flags(), r.online(), 1e-6 * r.status_age_us()};
      }
    }
    return got;
  };
  core::ControllerOutput out;
  cmd.omega_cmd_radps().resize(static_cast<size_t>(n));
  std::vector<double> cpu_us, period_us;
  cpu_us.reserve(1 << 16);
  period_us.reserve(1 << 16);
  Clock::time_point last_cycle{};
  std::uint32_t seq = 0;
  int exit_code = 0;
  bool ended = false;
  auto last_heard = Clock::now();
  auto last_ready = Clock::time_point{};
  bool heard_plant = false;
  bool answered = false;
  std::uint32_t last_seq = 0;

  while (!stop && !ended) {
    // Until the first measurement: tell the plant, repeatedly, that both directions match.
    if (!heard_plant && Clock::now() - last_ready > 100ms) {
      events.info(0, "ready", "controller matched the plant");
      last_ready = Clock::now();
    }
    if (!measurements.wait(50ms)) {
      while (events_in.take(ev)) ended |= std::string(ev.kind()) == "end";
      // Before the first measurement the plant may still be starting (30 s, as its barrier).
      if (Clock::now() - last_heard > (heard_plant ? peer_timeout : std::chrono::duration_cast<Clock::duration>(30s))) {
        events.error(m.sim_time_ns(), "peer_silent",
                     "no state measurement from the plant for " + std::to_string(rc.peer_timeout_s) + " s");
        log << "controller: plant silent for " << rc.peer_timeout_s << " s, stopping\n";
        exit_code = 3;
        break;
      }
      continue;
    }
    last_heard = Clock::now();
    heard_plant = true;
    while (measurements.take(m)) {
      // The plant re-sends a measurement it got no answer to (matching races): answer once.
      if (answered && m.seq() == last_seq) continue;
      answered = true;
      last_seq = m.seq();
      const double cpu0 = thread_cpu_s();
      // Lockstep: use the telemetry of this tick's time (SIL: the plant publishes it with the
      // measurement; HIL: the bridge, once every Status due by then is in), so a run is
      // deterministic; a source that stops answering is waited for once, then no more until
      // heard again.
      take_telemetry();
      if (lockstep && m.sim_time_ns() > 0 && tel_time_ns < m.sim_time_ns() && tel_live) {
        const auto deadline = Clock::now() + tel_wait;
        while (tel_time_ns < m.sim_time_ns() && Clock::now() < deadline && !stop) {
          if (telemetry_in.wait(5ms)) take_telemetry();
        }
        if (tel_time_ns < m.sim_time_ns()) {
          tel_live = false;
          events.warn(m.sim_time_ns(), "telemetry_silent", "no ESC telemetry for this tick: continuing without waiting for it");
        }
      } else if (!tel_live && tel_time_ns >= m.sim_time_ns()) {
        tel_live = true;
      }
      // Telemetry older than the silence timeout counts as silent, rotor by rotor.
      const double tel_age_s = 1e-9 * (static_cast<double>(m.sim_time_ns()) - static_cast<double>(tel_time_ns));
      for (auto& r : reports) {
        if (lockstep && tel_age_s > failsafe_cfg.silence_timeout_s) r.online = false;
      }
      if (m.valid()) {
        controller.update(1e-9 * static_cast<double>(m.sim_time_ns()), to_state(m), ref, reports, dt_s, out);
        for (const core::FailsafeEvent& e : controller.events()) {
          std::string text = e.reason;
          if (e.rotor >= 0) text = "rotor " + std::to_string(e.rotor + 1) + ": " + text;
          text += " (rotors off: " + mask_text(e.mask) + ")";
          if (e.kind == core::FailsafeEvent::Kind::kNoStaticHover || e.kind == core::FailsafeEvent::Kind::kLossDetected) {
            events.error(static_cast<std::uint64_t>(std::llround(e.t_s * 1e9)), core::to_string(e.kind), text);
          } else {
            events.warn(static_cast<std::uint64_t>(std::llround(e.t_s * 1e9)), core::to_string(e.kind), text);
          }
          log << "controller: t = " << e.t_s << " s: " << core::to_string(e.kind) << ": " << text << "\n";
        }
        controller.clear_events();
      } else {
        // Before the first measurement arrives: hold the hover input (open loop).
        out = core::ControllerOutput{};
        out.omega_cmd_radps = core::expand_to_all(analysis.hover_input.speed_radps, analysis.active, n);
      }
      cmd.sim_time_ns(m.sim_time_ns());
      cmd.seq(m.seq());
      const bool failsafe = controller.mode() != core::FailsafeMode::kNominal;
      cmd.controller_mode(failsafe ? msg::CONTROLLER_MODE_FAILSAFE : msg::CONTROLLER_MODE_NOMINAL);
      cmd.disabled_rotors_mask(controller.disabled_mask());
      for (int i = 0; i < n; ++i) cmd.omega_cmd_radps()[static_cast<size_t>(i)] = out.omega_cmd_radps[i];
      commands.write(cmd);
      const auto now = Clock::now();
      cpu_us.push_back(1e6 * (thread_cpu_s() - cpu0));
      if (last_cycle != Clock::time_point{}) period_us.push_back(std::chrono::duration<double, std::micro>(now - last_cycle).count());
      last_cycle = now;

      st.sim_time_ns(m.sim_time_ns());
      st.seq(seq++);
      st.measurement_valid(m.valid());
      st.mode(failsafe ? msg::CONTROLLER_MODE_FAILSAFE : msg::CONTROLLER_MODE_NOMINAL);
      st.law(out.law == core::ControlLaw::kFullPose ? msg::CONTROL_LAW_FULL_POSE : msg::CONTROL_LAW_STATIC_HOVER);
      st.failed_rotors_mask(controller.disabled_mask());
      st.saturated_rotors_mask(out.saturated_mask);
      st.moment_scaled(out.moment_scaled);
      put3(st.d_star_B(), controller.active().d_star_B());
      put3(st.e_p_W_m(), out.e_p_W_m);
      put3(st.e_R(), out.e_R);
      st.psi(out.psi);
      put3(st.f_r_W_N(), out.f_r_W_N);
      put3(st.tau_r_B_Nm(), out.tau_r_B_Nm);
      put3(st.spurious_force_W_N(), out.spurious_force_W_N);
      status.write(st);
    }
    while (events_in.take(ev)) ended |= std::string(ev.kind()) == "end";
  }
  // Let the recorder and the plant receive everything before the participant goes away.
  commands.wait_acknowledged(5s);
  status.wait_acknowledged(5s);
  events.writer().wait_acknowledged(5s);

  nlohmann::json stats;
  stats["cycles"] = cpu_us.size();
  stats["cpu_us_per_cycle_mean"] = cpu_us.empty() ? 0.0 : std::accumulate(cpu_us.begin(), cpu_us.end(), 0.0) / static_cast<double>(cpu_us.size());
  stats["cpu_us_per_cycle_p99"] = percentile(cpu_us, 0.99);
  stats["period_us_p50"] = percentile(period_us, 0.5);
  stats["period_us_p99"] = percentile(period_us, 0.99);
  stats["period_us_max"] = period_us.empty() ? 0.0 : *std::max_element(period_us.begin(), period_us.end());
  // Real time: cycles that came more than a whole period late (a skipped control cycle).
  const double nominal_us = 1e6 / rc.control_rate_hz;
  stats["deadline_misses"] = std::count_if(period_us.begin(), period_us.end(), [&](double p) { return p > 2.0 * nominal_us; });
  stats["failed_writes"] = commands.failed_writes() + status.failed_writes();
  stats["published"] = {{dds::topics::kRotorCommand, commands.written()}, {dds::topics::kControllerStatus, status.written()}};
  std::ofstream(rc.run_dir + "/controller_stats.json") << stats.dump(2) << "\n";
  log << "controller: " << cpu_us.size() << " cycles, exit " << exit_code << "\n";
  return exit_code;
}

}  // namespace hil::controller
