#include "hil/plant/plant_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ostream>

#include "hil/core/analysis.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/dds/node_stats.hpp"

namespace hil::plant {

namespace {

using dds::thread_cpu_s;
using namespace std::chrono_literals;
using node::Clock;

template <class A>
void put_state(A& p, A& v, auto& q, A& w, const core::RigidBodyState& s) {
  p = {s.p_W_m.x(), s.p_W_m.y(), s.p_W_m.z()};
  v = {s.v_W_mps.x(), s.v_W_mps.y(), s.v_W_mps.z()};
  q = {s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z()};
  w = {s.omega_B_radps.x(), s.omega_B_radps.y(), s.omega_B_radps.z()};
}

BulletPlantConfig plant_config(const config::RunConfig& rc) {
  BulletPlantConfig pc;
  pc.physics_rate_hz = rc.physics_rate_hz;
  pc.ground_height_m = rc.ground_z_m;
  pc.initial_state.p_W_m = rc.p0_W_m;
  pc.initial_state.v_W_mps = rc.v0_W_mps;
  pc.initial_state.q_WB = rc.q0_WB.normalized();
  pc.initial_state.omega_B_radps = rc.omega0_B_radps;
  return pc;
}

core::StateSensorConfig sensor_config(const config::RunConfig& rc) {
  core::StateSensorConfig sc;
  sc.sample_rate_hz = rc.sensor_rate_hz;
  sc.delay_ns = static_cast<std::int64_t>(std::llround(rc.sensor_delay_s * 1e9));
  sc.noise_scale = rc.sensor_noise_scale;
  sc.seed = rc.seed * 2;
  return sc;
}

// The shared motor model, one per rotor, at hover speed or at rest as the run starts.
std::vector<core::MotorModel> motor_models(const config::LoadedRun& run) {
  const core::Airframe& airframe = run.airframe.airframe;
  const config::RunConfig& rc = run.config;
  const core::AirframeAnalysis& analysis = run.analysis;
  const int n = airframe.n_rotors();
  const Eigen::VectorXd hover = core::expand_to_all(analysis.hover_input.speed_radps, analysis.active, n);
  std::vector<core::MotorModel> motors;
  for (int i = 0; i < n; ++i) {
    const core::Rotor& rotor = airframe.rotors[static_cast<size_t>(i)];
    motors.emplace_back(rotor, core::seed000_motor_config(rotor, rc.motor_quantization_bits, rc.motor_noise));
    motors.back().reset(rc.start_at_hover_speed && analysis.hover_input.defined ? hover[i] : 0.0);
  }
  return motors;
}

}  // namespace

PlantNode::PlantNode(const config::LoadedRun& run, node::Ports& ports, node::Lifecycle& lifecycle, std::ostream& log,
                     std::function<Clock::time_point()> clock, std::function<Clock::time_point()> wall_clock)
    : rc_(run.config),
      lifecycle_(lifecycle),
      log_(log),
      clock_(std::move(clock)),
      wall_clock_(wall_clock ? std::move(wall_clock) : clock_),
      af_(run.airframe),
      n_(af_.airframe.n_rotors()),
      lockstep_(rc_.time_mode == config::TimeMode::kLockstep),
      dt_ns_(static_cast<std::int64_t>(std::llround(1e9 / rc_.control_rate_hz))),
      sub_ns_(static_cast<std::int64_t>(std::llround(1e9 / rc_.physics_rate_hz))),
      substeps_(static_cast<int>(dt_ns_ / sub_ns_)),
      ticks_(static_cast<std::uint32_t>(std::llround(rc_.duration_s * rc_.control_rate_hz))),
      peer_timeout_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(rc_.peer_timeout_s))),
      plant_(af_.airframe, plant_config(rc_)),
      sensor_(sensor_config(rc_)),
      truth_out_(ports.output<node::topic::VehicleState>()),
      meas_out_(ports.output<node::topic::StateMeasurement>()),
      events_(ports, "plant") {
  // Who the plant talks to is the wiring table's: SIL it runs and reports the motors and
  // takes the commands; HIL it takes the bridge's telemetry (the lockstep handshake).
  const node::Wiring wiring = node::Wiring::of(rc_);
  if (wiring.publishes(node::NodeName::kPlant, node::topic::EscTelemetry::name))
    esc_out_ = &ports.output<node::topic::EscTelemetry>();
  if (wiring.takes(node::NodeName::kPlant, node::topic::EscTelemetry::name)) esc_in_ = &ports.input<node::topic::EscTelemetry>();
  if (wiring.takes(node::NodeName::kPlant, node::topic::RotorCommand::name)) cmd_in_ = &ports.input<node::topic::RotorCommand>();
  std::vector<core::MotorModel> motors = motor_models(run);
  speeds_.resize(static_cast<size_t>(n_));
  commanded_.resize(static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    speeds_[static_cast<size_t>(i)] = motors[static_cast<size_t>(i)].effective_speed_radps();
    commanded_[static_cast<size_t>(i)] = motors[static_cast<size_t>(i)].state().setpoint_radps;
  }
  if (esc_in_) {  // the motors are the ESCs': wired to them, or flown on their telemetry
    auto w = std::make_unique<WiredMotors>(rc_, motors, substeps_, 1e-9 * static_cast<double>(sub_ns_), events_, log_);
    wired_ = w.get();
    rotors_ = std::move(w);
  } else {
    auto s = std::make_unique<SilMotors>(std::move(motors), rc_.seed, 1e-9 * static_cast<double>(sub_ns_));
    sil_ = s.get();
    rotors_ = std::move(s);
  }
  esc_.rotors().resize(static_cast<size_t>(n_));
  for (const config::Fault& f : rc_.faults) {
    if (f.kind != config::FaultKind::kProcessKill && f.kind != config::FaultKind::kProcessFreeze) continue;
    ProcessOutage o;
    o.from_s = f.t_s;
    o.to_s = f.duration_s > 0.0 ? f.t_s + f.duration_s : 1e300;  // no restart: to the end
    if (f.kind == config::FaultKind::kProcessKill && f.duration_s > 0.0) o.restarting = node::node_named(f.node);
    outages_.push_back(o);
  }
  for (int i = 0; i < n_; ++i) esc_.rotors()[static_cast<size_t>(i)].node_id(static_cast<uint8_t>(i));
}

// The start barrier: every peer of the run is ready (so the controller and the recorder
// hear the first sample), and in HIL every ESC's motor is wired.
void PlantNode::prepare(Clock::time_point) {
  if (wired_) wired_->accept_connections();
}

bool PlantNode::ready(std::string& waiting_for) const {
  if (!lifecycle_.ready(node::Wiring::of(rc_).nodes(), waiting_for)) return false;
  if (wired_ && !wired_->all_connected()) {
    waiting_for = "motors wired: " + std::to_string(wired_->connected()) + " of " + std::to_string(wired_->wired());
    return false;
  }
  return true;
}

void PlantNode::publish_truth(std::uint32_t k, std::int64_t t_ns, const core::RigidBodyState& s) {
  truth_.sim_time_ns(static_cast<uint64_t>(t_ns));
  truth_.seq(k);
  put_state(truth_.p_W_m(), truth_.v_W_mps(), truth_.q_WB(), truth_.omega_B_radps(), s);
  truth_out_.write(truth_);
}

void PlantNode::publish_esc(std::uint32_t k, std::int64_t t_ns) {
  if (!esc_out_) return;
  esc_.sim_time_ns(static_cast<uint64_t>(t_ns));
  esc_.seq(k);
  for (int i = 0; i < n_; ++i) {
    auto& r = esc_.rotors()[static_cast<size_t>(i)];
    const core::MotorModel& m = sil_->motors()[static_cast<size_t>(i)];
    const std::uint32_t flags = core::motor_failure_flags(m.state());
    r.omega_radps(m.output_speed_radps());
    r.failure_flags(flags);
    r.health(static_cast<msg::Health>(core::esc_health(flags)));
    r.online(true);
    r.status_age_us(0);
  }
  esc_out_->write(esc_);
}

// Drill faults the plant carries out: sensor faults, and rotor faults in SIL (HIL: the ESCs).
void PlantNode::apply_faults(std::int64_t t_ns) {
  const double t_s = 1e-9 * static_cast<double>(t_ns);
  for (; next_fault_ < rc_.faults.size() && rc_.faults[next_fault_].t_s <= t_s + 1e-12; ++next_fault_) {
    const config::Fault& f = rc_.faults[next_fault_];
    if (!f.is_rotor() || !sil_) continue;
    for (int r : f.rotors) sil_->motors()[static_cast<size_t>(r)].apply(*f.motor_fault());
    events_.warn(static_cast<uint64_t>(t_ns), "fault", config::fault_text(f));
  }
  apply_sensor_faults(t_s);
}

void PlantNode::apply_sensor_faults(double t_s) {
  bool dropout = false;
  double extra_delay_s = 0.0, noise = rc_.sensor_noise_scale;
  for (const config::Fault& f : rc_.faults) {
    if (!f.is_sensor() || !f.active_at(t_s)) continue;
    dropout |= f.kind == config::FaultKind::kSensorDropout;
    if (f.kind == config::FaultKind::kSensorDelay) extra_delay_s = f.value;
    if (f.kind == config::FaultKind::kSensorNoise) noise = rc_.sensor_noise_scale * f.value;
  }
  if (dropout != sensor_.dropout() || noise != sensor_.config().noise_scale ||
      std::llround(extra_delay_s * 1e9) != sensor_.extra_delay_ns()) {
    events_.warn(static_cast<uint64_t>(std::llround(t_s * 1e9)), "sensor_fault",
                 "sensor: dropout " + std::string(dropout ? "on" : "off") + ", extra delay " + std::to_string(extra_delay_s) +
                     " s, noise x" + std::to_string(rc_.sensor_noise_scale > 0 ? noise / rc_.sensor_noise_scale : 0.0));
  }
  sensor_.set_dropout(dropout);
  sensor_.set_extra_delay_ns(std::llround(extra_delay_s * 1e9));
  sensor_.set_noise_scale(noise);
}

void PlantNode::start_tick(Clock::time_point now) {
  const bool sampled = dds::cpu_sampled(k_);
  const double cpu0 = sampled ? thread_cpu_s() : 0.0;
  const std::int64_t t = t_ns();
  if (!rc_.faults.empty()) apply_faults(t);
  const core::RigidBodyState s = plant_.state();
  sensor_.sample(t, s);
  publish_esc(k_, t);
  meas_.sim_time_ns(static_cast<uint64_t>(t));
  meas_.seq(k_);
  if (const auto m = sensor_.latest(t)) {
    meas_.valid(true);
    meas_.sample_time_ns(static_cast<uint64_t>(m->sample_time_ns));
    put_state(meas_.p_W_m(), meas_.v_W_mps(), meas_.q_WB(), meas_.omega_B_radps(), m->state);
  } else {
    meas_.valid(false);
  }
  meas_out_.write(meas_);
  publish_truth(k_, t, s);  // last: the controller waits for the two before it, the recorder does not
  if (sampled) cpu_s_ += thread_cpu_s() - cpu0;
  await_since_ = last_send_ = now;
  phase_ = Phase::kAwaitAnswer;
}

void PlantNode::silent(const std::string& what) {
  fail("peer_silent", "no " + what + " for " + std::to_string(rc_.peer_timeout_s) + " s");
}

// Lockstep: the tick's answer (SIL: the command of tick k; HIL: the bridge's telemetry of
// tick k). The measurement is sent again now and then in case its reader missed it while
// (re)matching; a peer silent for the peer timeout ends the run (exit status 3).
bool PlantNode::await_answer(Clock::time_point now, node::Wake& wake) {
  if (esc_in_) {
    while (esc_in_->take(esc_)) {
      if (esc_.seq() != k_) continue;
      got_telemetry_ = true;
      wired_->telemetry(esc_);
    }
  }
  if (cmd_in_) {  // SIL; HIL with rotors on telemetry (their motor models run on the command)
    while (cmd_in_->take(cmd_)) {
      if (cmd_.seq() == k_ && cmd_.omega_cmd_radps().size() == static_cast<size_t>(n_)) {
        got_command_ = true;
        for (int i = 0; i < n_; ++i) commanded_[static_cast<size_t>(i)] = cmd_.omega_cmd_radps()[static_cast<size_t>(i)];
      } else {
        ++stale_commands_;
      }
    }
  }
  if ((got_telemetry_ || !esc_in_) && (got_command_ || !cmd_in_)) {
    got_telemetry_ = got_command_ = false;
    return true;
  }
  if (now - await_since_ > peer_timeout_) {
    silent(esc_in_ && !got_telemetry_ ? "ESC telemetry from the CAN bridge" : "rotor command from the controller");
    return false;
  }
  if (now - last_send_ >= 100ms) {
    meas_out_.write(meas_);
    ++resent_;
    last_send_ = now;
  }
  wake = {esc_in_ && !got_telemetry_ ? static_cast<node::Waitable*>(esc_in_) : cmd_in_, last_send_ + 100ms - now};
  return false;
}

// While a drill has a process down on purpose, deadline misses are the drill's doing: a
// frozen or killed process until it resumes, and a killed DDS node until its restart is
// running (its start-up, a process and a participant from scratch, is a CPU burst the drill
// causes). A killed virtual ESC (no DDS node) for its configured time.
bool PlantNode::drill_outage(double t_s) {
  for (ProcessOutage& o : outages_) {
    if (t_s < o.from_s || o.over) continue;
    if (!o.restarting) {
      if (t_s < o.to_s) return true;
      continue;
    }
    // The killed node's states are counted from the kill on: the restart's "ready" and
    // "running" come after it.
    if (o.samples_at_kill == kNotKilled) o.samples_at_kill = lifecycle_.peer_samples(*o.restarting);
    o.over = lifecycle_.peer_samples(*o.restarting) > o.samples_at_kill && lifecycle_.peer(*o.restarting) == msg::NODE_RUNNING;
    if (!o.over) return true;
  }
  return false;
}

// Real time: the newest command. Like an ESC, a motor whose command stops for 200 ms goes
// to zero.
void PlantNode::take_realtime_commands() {
  const std::int64_t t = t_ns();
  if (esc_in_) {
    bool any = false;
    while (esc_in_->take(esc_)) any = true;
    if (any) wired_->telemetry(esc_);
    if (!cmd_in_) return;
  }
  while (cmd_in_->take(cmd_)) {
    if (cmd_.omega_cmd_radps().size() != static_cast<size_t>(n_)) continue;
    for (int i = 0; i < n_; ++i) commanded_[static_cast<size_t>(i)] = cmd_.omega_cmd_radps()[static_cast<size_t>(i)];
    last_command_ns_ = t;
    newest_command_seq_ = cmd_.seq();
  }
  // The answer to the previous tick's measurement is due by now (one tick of latency),
  // except while the drill has a process down on purpose and until the restarted node
  // answers again: that is the drill's outage, not a missed deadline.
  const bool late_answer = k_ > 1 && newest_command_seq_ + 1 < k_;
  if (drill_outage(1e-9 * static_cast<double>(t))) in_outage_ = true;
  if (!late_answer) in_outage_ = false;
  if (late_answer) ++(in_outage_ ? outage_late_commands_ : late_commands_);
  if (t - last_command_ns_ > std::llround(core::kEscCommandTimeout_s * 1e9)) std::fill(commanded_.begin(), commanded_.end(), 0.0);
}

void PlantNode::finish_tick() {
  const bool sampled = dds::cpu_sampled(k_);  // the same tick as its start_tick
  const double cpu1 = sampled ? thread_cpu_s() : 0.0;
  rotors_->begin_tick(t_ns() + dt_ns_, commanded_);
  for (int sub = 0; sub < substeps_; ++sub) {
    rotors_->substep(sub, speeds_);
    plant_.set_rotor_speeds(speeds_);
    plant_.step_ns(sub_ns_);
  }
  if (!sampled) return;
  cpu_s_ += thread_cpu_s() - cpu1;
  ++cpu_ticks_;
}

// Real time: tick k is due done by wall0 + (k + 1) dt. A late tick is a deadline miss; the
// physics still takes its fixed substeps (the plant runs behind, never skips).
void PlantNode::keep_pace(Clock::time_point now) {
  deadline_ = wall0_ + std::chrono::nanoseconds((k_ + 1) * dt_ns_);
  if (now > deadline_ && (in_outage_ || drill_outage(1e-9 * static_cast<double>(t_ns())))) {
    ++outage_deadline_misses_;  // while the drill restarts a process on purpose (CPU burst)
  } else if (now > deadline_) {
    ++deadline_misses_;
    max_late_s_ = std::max(max_late_s_, std::chrono::duration<double>(now - deadline_).count());
  }
}

node::Wake PlantNode::step(Clock::time_point) {
  Clock::time_point now = clock_();
  if (!started_) {
    started_ = true;
    wall0_ = now;
    wall_start_ = wall_clock_();
    events_.info(0, "start",
                 std::string("plant started: ") + af_.airframe.name + ", " + config::to_string(rc_.time_mode) + ", " +
                     std::to_string(rc_.duration_s) + " s");
  }
  if (phase_ == Phase::kSleep) {
    if (now < deadline_) return {nullptr, deadline_ - now};
    phase_ = Phase::kStartTick;
  }
  if (phase_ == Phase::kStartTick) {
    if (k_ >= ticks_) {
      done_ = true;
      return {};
    }
    start_tick(now);
  }
  node::Wake wake;
  if (lockstep_ && !await_answer(now, wake)) return wake;
  if (!lockstep_) take_realtime_commands();
  finish_tick();
  now = clock_();
  if (!lockstep_) keep_pace(now);
  ++k_;
  phase_ = lockstep_ ? Phase::kStartTick : Phase::kSleep;
  return {};
}

void PlantNode::end(Clock::time_point) {
  wall_s_ = std::chrono::duration<double>(wall_clock_() - wall_start_).count();
  const std::int64_t t_end_ns = static_cast<std::int64_t>(plant_.time_ns());
  if (done_ && !failure()) {
    publish_truth(ticks_, t_end_ns, plant_.state());  // the final state, at t = duration
    publish_esc(ticks_, t_end_ns);
    events_.info(static_cast<uint64_t>(t_end_ns), "end", "run complete");
  } else {
    events_.warn(static_cast<uint64_t>(t_end_ns), "end", failure() ? "run aborted" : "run stopped by request");
  }
}

void PlantNode::stats(nlohmann::json& j) const {
  const double sim_s = 1e-9 * static_cast<double>(plant_.time_ns());
  j["sim_s"] = sim_s;
  j["wall_s"] = wall_s_;
  j["realtime_factor"] = wall_s_ > 0 ? sim_s / wall_s_ : 0.0;
  const double ticks_run = static_cast<double>(plant_.time_ns()) / static_cast<double>(dt_ns_);
  j["ticks"] = ticks_run;
  j["cpu_us_per_tick"] = cpu_ticks_ > 0 ? 1e6 * cpu_s_ / static_cast<double>(cpu_ticks_) : 0.0;
  j["stale_commands"] = stale_commands_;
  j["resent_measurements"] = resent_;
  j["on_ground"] = plant_.on_ground();
  j["final_z_m"] = plant_.state().p_W_m.z();
  if (!lockstep_) {
    j["deadline_misses"] = deadline_misses_;
    j["deadline_misses_in_drill_outages"] = outage_deadline_misses_;
    j["max_late_ms"] = 1e3 * max_late_s_;
    if (!esc_in_) {
      j["late_commands"] = late_commands_;
      j["late_commands_in_drill_outages"] = outage_late_commands_;
    }
  }
  rotors_->stats(j);
}

int run_plant_node(const node::ProcessContext& context) {
  node::DdsProcess process(context, node::NodeName::kPlant);
  PlantNode plant(context.run, process.ports, process.lifecycle, context.log);
  const int exit_code = process.run(plant);
  context.log << "plant: " << 1e-9 * static_cast<double>(plant.body().time_ns()) << " s simulated in " << plant.wall_s()
      << " s wall, exit " << exit_code << std::endl;
  return exit_code;
}

}  // namespace hil::plant
