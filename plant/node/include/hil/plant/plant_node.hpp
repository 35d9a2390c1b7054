// The plant node: owns simulation time. Each control tick it publishes the true state, the
// delayed noisy measurement and (SIL) the ESC telemetry, then (lockstep) waits for the
// tick's answer—the controller's command (SIL) or the bridge's telemetry (HIL)—or (real
// time) takes the newest command and keeps the wall-clock pace; the rotors (rotor_actuation.hpp)
// and the Bullet body then advance one tick.
#pragma once

#include <atomic>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <vector>

#include "hil/config/loaded_run.hpp"
#include "hil/core/sensor.hpp"
#include "hil/node/events.hpp"
#include "hil/node/node.hpp"
#include "hil/plant/bullet_plant.hpp"
#include "hil/plant/rotor_actuation.hpp"

namespace hil::plant {

class PlantNode final : public node::Node {
 public:
  // `clock` times the real-time deadlines and the lockstep waits (tests and in-process runs:
  // the simulated clock); `wall_clock` wall_s (default: `clock`).
  PlantNode(const config::LoadedRun& run, node::Ports& ports, node::Lifecycle& lifecycle, std::ostream& log,
            std::function<node::Clock::time_point()> clock = node::Clock::now,
            std::function<node::Clock::time_point()> wall_clock = nullptr);
  std::string name() const override { return "plant"; }
  void prepare(node::Clock::time_point now) override;
  bool ready(std::string& waiting_for) const override;
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return done_; }
  void end(node::Clock::time_point now) override;
  std::uint64_t sim_time_ns() const override { return static_cast<std::uint64_t>(t_ns()); }
  void stats(nlohmann::json& j) const override;
  node::Events* events() override { return &events_; }
  const BulletPlant& body() const { return plant_; }
  double wall_s() const { return wall_s_; }

 private:
  enum class Phase { kStartTick, kAwaitAnswer, kSleep };
  std::int64_t t_ns() const { return static_cast<std::int64_t>(k_) * dt_ns_; }
  void start_tick(node::Clock::time_point now);
  void publish_truth(std::uint32_t k, std::int64_t t_ns, const core::RigidBodyState& s);
  void publish_esc(std::uint32_t k, std::int64_t t_ns);
  void apply_faults(std::int64_t t_ns);
  void apply_sensor_faults(double t_s);
  // Lockstep: the tick's answer is in (true), or still awaited (Wake), or the peer is silent.
  bool await_answer(node::Clock::time_point now, node::Wake& wake);
  void take_realtime_commands();
  void finish_tick();
  void keep_pace(node::Clock::time_point now);
  void silent(const std::string& what);
  bool drill_outage(double t_s);

  const config::RunConfig& rc_;
  node::Lifecycle& lifecycle_;
  std::ostream& log_;
  std::function<node::Clock::time_point()> clock_, wall_clock_;
  const config::AirframeFile& af_;
  const int n_;
  const bool lockstep_;
  const std::int64_t dt_ns_, sub_ns_;
  const int substeps_;
  const std::uint32_t ticks_;
  const node::Clock::duration peer_timeout_;
  BulletPlant plant_;
  core::StateSensor sensor_;

  node::Output<node::topic::VehicleState>& truth_out_;
  node::Output<node::topic::StateMeasurement>& meas_out_;
  node::Output<node::topic::EscTelemetry>* esc_out_ = nullptr;  // SIL
  node::Input<node::topic::EscTelemetry>* esc_in_ = nullptr;    // HIL
  node::Input<node::topic::RotorCommand>* cmd_in_ = nullptr;    // SIL; HIL with rotors on telemetry
  node::Events events_;
  SilMotors* sil_ = nullptr;
  WiredMotors* wired_ = nullptr;
  std::unique_ptr<RotorActuation> rotors_;

  msg::VehicleState truth_;
  msg::StateMeasurement meas_;
  msg::EscTelemetry esc_;
  msg::RotorCommand cmd_;
  std::vector<double> speeds_, commanded_;
  Phase phase_ = Phase::kStartTick;
  std::uint32_t k_ = 0;
  bool started_ = false, done_ = false;
  bool got_telemetry_ = false, got_command_ = false;  // lockstep: this tick's answers so far
  node::Clock::time_point wall0_{}, await_since_{}, last_send_{}, deadline_{};
  node::Clock::time_point wall_start_{};  // on wall_clock_
  double cpu_s_ = 0.0, max_late_s_ = 0.0;
  std::uint64_t cpu_ticks_ = 0;  // the ticks cpu_s_ sums (dds::cpu_sampled)
  std::uint64_t deadline_misses_ = 0, late_commands_ = 0, outage_late_commands_ = 0, outage_deadline_misses_ = 0;
  std::uint64_t stale_commands_ = 0, resent_ = 0;
  std::size_t next_fault_ = 0;
  std::int64_t last_command_ns_ = 0;
  std::uint32_t newest_command_seq_ = 0;
  bool in_outage_ = false;
  // The drill's process faults (drill_outage): from the fault until `to_s`, or for a killed
  // DDS node that restarts, until the restart runs (its state samples after the kill).
  static constexpr std::uint64_t kNotKilled = ~std::uint64_t{0};
  struct ProcessOutage {
    double from_s = 0.0, to_s = 0.0;
    std::optional<node::NodeName> restarting;
    std::uint64_t samples_at_kill = kNotKilled;
    bool over = false;
  };
  std::vector<ProcessOutage> outages_;
  double wall_s_ = 0.0;
};

// The plant process. Returns the exit status: 0 run complete, 3 a peer was lost (event
// logged).
int run_plant_node(const node::ProcessContext& context);

}  // namespace hil::plant
