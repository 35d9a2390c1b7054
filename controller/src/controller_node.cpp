#include "hil/controller/controller_node.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <ostream>

#include "hil/core/controller.hpp"
#include "hil/dds/node_stats.hpp"

namespace hil::controller {

namespace {

using dds::percentile;
using dds::thread_cpu_s;
using namespace std::chrono_literals;
using node::Clock;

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

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

}  // namespace

ControllerNode::ControllerNode(const config::LoadedRun& run, node::Ports& ports, std::ostream& log)
    : rc_(run.config),
      log_(log),
      af_(run.airframe),
      failsafe_cfg_(config::failsafe_for(af_.failsafe, rc_)),
      controller_(af_.airframe, af_.controller, failsafe_cfg_),
      analysis_(run.analysis),
      n_(af_.airframe.n_rotors()),
      lockstep_(rc_.time_mode == config::TimeMode::kLockstep),
      dt_s_(1.0 / rc_.control_rate_hz),
      peer_timeout_(seconds(rc_.peer_timeout_s)),
      telemetry_wait_(std::min(peer_timeout_ / 4, Clock::duration(500ms))),
      measurements_(ports.input<node::topic::StateMeasurement>()),
      telemetry_(ports.input<node::topic::EscTelemetry>()),
      commands_(ports.output<node::topic::RotorCommand>()),
      status_(ports.output<node::topic::ControllerStatus>()),
      events_(ports, "controller") {
  ref_.p_W_m = rc_.p_ref_W_m;
  ref_.R_WR = rc_.q_ref_WR.normalized().toRotationMatrix();
  reports_.reserve(static_cast<size_t>(n_));
  cmd_.omega_cmd_radps().resize(static_cast<size_t>(n_));
  cpu_us_.reserve(1 << 16);
  period_us_.reserve(1 << 16);
}

// The ports matched (the framework checked them against the wiring table): in particular
// every reader of the commands, because each measurement is answered once and an answer
// lost to a reader that had not matched yet would stall the run.
void ControllerNode::activate(Clock::time_point now) {
  last_heard_ = now;
  log_ << "controller: " << af_.airframe.name << ", law "
       << (controller_.active().full_pose_capable() ? "full pose (fallback static hover)" : "static hover") << ", d* = ["
       << controller_.active().d_star_B().transpose()
       << "], on a rotor loss stop the opposite rotor: " << core::to_string(failsafe_cfg_.stop_opposite) << "\n";
}

bool ControllerNode::take_telemetry() {
  bool got = false;
  while (telemetry_.take(tel_)) {
    if (tel_.rotors().size() != static_cast<size_t>(n_)) continue;
    got = true;
    tel_time_ns_ = tel_.sim_time_ns();
    reports_.resize(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      const auto& r = tel_.rotors()[static_cast<size_t>(i)];
      reports_[static_cast<size_t>(i)] = {r.omega_radps(), r.failure_flags(), r.online(), 1e-6 * r.status_age_us()};
    }
  }
  return got;
}

// Lockstep: the telemetry of this tick's time, waited for by the rule (telemetry_rule.hpp).
bool ControllerNode::telemetry_due(Clock::time_point now) {
  take_telemetry();
  const std::uint64_t t = m_.sim_time_ns();
  if (!waiting_for_telemetry_) {
    if (!lockstep_ || !telemetry_rule_.must_wait(t, tel_time_ns_)) return true;
    waiting_for_telemetry_ = true;
    telemetry_deadline_ = now + telemetry_wait_;
    return false;
  }
  if (tel_time_ns_ < t && now < telemetry_deadline_) return false;
  waiting_for_telemetry_ = false;
  if (tel_time_ns_ < t) {
    telemetry_rule_.silent();
    events_.warn(t, "telemetry_silent", "no ESC telemetry for this tick: continuing without waiting for it");
  }
  return true;
}

node::Wake ControllerNode::step(Clock::time_point now) {
  if (waiting_for_telemetry_) {
    if (!telemetry_due(now)) return {&telemetry_, std::min(telemetry_deadline_ - now, Clock::duration(5ms))};
    cycle(now);
  }
  while (measurements_.take(m_)) {
    last_heard_ = now;
    heard_plant_ = true;
    // The plant re-sends a measurement it got no answer to (matching races): answer once.
    if (answered_ && m_.seq() == last_seq_) continue;
    answered_ = true;
    last_seq_ = m_.seq();
    if (!telemetry_due(now)) return {&telemetry_, std::min(telemetry_deadline_ - now, Clock::duration(5ms))};
    cycle(now);
  }
  // Before the first measurement the plant may still be starting (30 s, as its barrier).
  if (now - last_heard_ > (heard_plant_ ? peer_timeout_ : Clock::duration(30s))) {
    fail("peer_silent", "no state measurement from the plant for " + std::to_string(rc_.peer_timeout_s) + " s");
  }
  return {&measurements_, 50ms};
}

void ControllerNode::publish_failsafe_events() {
  for (const core::FailsafeEvent& e : controller_.events()) {
    std::string text = e.reason;
    if (e.rotor >= 0) text = "rotor " + std::to_string(e.rotor + 1) + ": " + text;
    text += " (rotors off: " + mask_text(e.mask) + ")";
    const auto t_ns = static_cast<std::uint64_t>(std::llround(e.t_s * 1e9));
    const bool loss = e.kind == core::FailsafeEvent::Kind::kNoStaticHover || e.kind == core::FailsafeEvent::Kind::kLossDetected;
    events_.publish(t_ns, loss ? msg::EVENT_ERROR : msg::EVENT_WARNING, core::to_string(e.kind), text);
    log_ << "controller: t = " << e.t_s << " s: " << core::to_string(e.kind) << ": " << text << "\n";
  }
  controller_.clear_events();
}

void ControllerNode::cycle(Clock::time_point now) {
  const bool sampled = dds::cpu_sampled(cycles_++);
  const double cpu0 = sampled ? thread_cpu_s() : 0.0;
  // Telemetry older than the silence timeout counts as silent, rotor by rotor.
  const double tel_age_s = 1e-9 * (static_cast<double>(m_.sim_time_ns()) - static_cast<double>(tel_time_ns_));
  for (auto& r : reports_) {
    if (lockstep_ && tel_age_s > failsafe_cfg_.silence_timeout_s) r.online = false;
  }
  if (m_.valid()) {
    controller_.update(1e-9 * static_cast<double>(m_.sim_time_ns()), to_state(m_), ref_, reports_, dt_s_, out_);
    publish_failsafe_events();
  } else {
    // Before the first measurement arrives: hold the hover input (open loop).
    out_ = core::ControllerOutput{};
    out_.omega_cmd_radps = core::expand_to_all(analysis_.hover_input.speed_radps, analysis_.active, n_);
  }
  cmd_.sim_time_ns(m_.sim_time_ns());
  cmd_.seq(m_.seq());
  const bool failsafe = controller_.mode() != core::FailsafeMode::kNominal;
  cmd_.controller_mode(failsafe ? msg::CONTROLLER_MODE_FAILSAFE : msg::CONTROLLER_MODE_NOMINAL);
  cmd_.disabled_rotors_mask(controller_.disabled_mask());
  for (int i = 0; i < n_; ++i) cmd_.omega_cmd_radps()[static_cast<size_t>(i)] = out_.omega_cmd_radps[i];
  commands_.write(cmd_);
  if (sampled) cpu_us_.push_back(1e6 * (thread_cpu_s() - cpu0));
  // The period between answers, on the clock the framework gives (wall time in a process).
  if (last_cycle_ != Clock::time_point{})
    period_us_.push_back(std::chrono::duration<double, std::micro>(now - last_cycle_).count());
  last_cycle_ = now;
  write_status(out_, failsafe);
}

void ControllerNode::write_status(const core::ControllerOutput& out, bool failsafe) {
  st_.sim_time_ns(m_.sim_time_ns());
  st_.seq(status_seq_++);
  st_.measurement_valid(m_.valid());
  st_.mode(failsafe ? msg::CONTROLLER_MODE_FAILSAFE : msg::CONTROLLER_MODE_NOMINAL);
  st_.law(out.law == core::ControlLaw::kFullPose ? msg::CONTROL_LAW_FULL_POSE : msg::CONTROL_LAW_STATIC_HOVER);
  st_.failed_rotors_mask(controller_.disabled_mask());
  st_.saturated_rotors_mask(out.saturated_mask);
  st_.moment_scaled(out.moment_scaled);
  put3(st_.d_star_B(), controller_.active().d_star_B());
  put3(st_.e_p_W_m(), out.e_p_W_m);
  put3(st_.e_R(), out.e_R);
  st_.psi(out.psi);
  put3(st_.f_r_W_N(), out.f_r_W_N);
  put3(st_.tau_r_B_Nm(), out.tau_r_B_Nm);
  put3(st_.spurious_force_W_N(), out.spurious_force_W_N);
  status_.write(st_);
}

void ControllerNode::stats(nlohmann::json& j) const {
  j["cycles"] = cycles_;
  j["cpu_us_per_cycle_mean"] =
      cpu_us_.empty() ? 0.0 : std::accumulate(cpu_us_.begin(), cpu_us_.end(), 0.0) / static_cast<double>(cpu_us_.size());
  j["cpu_us_per_cycle_p99"] = percentile(cpu_us_, 0.99);
  j["period_us_p50"] = percentile(period_us_, 0.5);
  j["period_us_p99"] = percentile(period_us_, 0.99);
  j["period_us_max"] = period_us_.empty() ? 0.0 : *std::max_element(period_us_.begin(), period_us_.end());
  // Real time: cycles that came more than a whole period late (a skipped control cycle).
  const double nominal_us = 1e6 / rc_.control_rate_hz;
  j["deadline_misses"] = std::count_if(period_us_.begin(), period_us_.end(), [&](double p) { return p > 2.0 * nominal_us; });
}

int run_controller_node(const node::ProcessContext& context) {
  node::DdsProcess process(context, node::NodeName::kController);
  ControllerNode controller(context.run, process.ports, context.log);
  const int exit_code = process.run(controller);
  context.log << "controller: " << controller.stats_cycles() << " cycles, exit " << exit_code << std::endl;
  return exit_code;
}

}  // namespace hil::controller
