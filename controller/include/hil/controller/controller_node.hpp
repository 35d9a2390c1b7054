// The controller node: state measurement and ESC telemetry in, rotor command and controller
// status out (node framework, node/). One control cycle answers one measurement.
#pragma once

#include <atomic>
#include <iosfwd>
#include <vector>

#include "hil/config/loaded_run.hpp"
#include "hil/controller/telemetry_rule.hpp"
#include "hil/core/analysis.hpp"
#include "hil/core/failsafe.hpp"
#include "hil/node/events.hpp"
#include "hil/node/node.hpp"

namespace hil::controller {

class ControllerNode final : public node::Node {
 public:
  ControllerNode(const config::LoadedRun& run, node::Ports& ports, std::ostream& log);
  std::string name() const override { return "controller"; }
  void activate(node::Clock::time_point now) override;
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return false; }  // until the plant has ended
  node::Events* events() override { return &events_; }
  std::uint64_t sim_time_ns() const override { return m_.sim_time_ns(); }
  void stats(nlohmann::json& j) const override;
  std::uint64_t stats_cycles() const { return cycles_; }

 private:
  bool take_telemetry();
  // Whether the telemetry of this measurement's time is in (lockstep); false: wait for it.
  bool telemetry_due(node::Clock::time_point now);
  void cycle(node::Clock::time_point now);  // one measurement answered
  void publish_failsafe_events();
  void write_status(const core::ControllerOutput& out, bool failsafe);

  const config::RunConfig& rc_;
  std::ostream& log_;
  const config::AirframeFile& af_;
  const core::FailsafeConfig failsafe_cfg_;
  core::FailsafeController controller_;
  const core::AirframeAnalysis& analysis_;
  const int n_;
  const bool lockstep_;
  const double dt_s_;
  const node::Clock::duration peer_timeout_, telemetry_wait_;
  core::ControllerReference ref_;

  node::Input<node::topic::StateMeasurement>& measurements_;
  node::Input<node::topic::EscTelemetry>& telemetry_;
  node::Output<node::topic::RotorCommand>& commands_;
  node::Output<node::topic::ControllerStatus>& status_;
  node::Events events_;

  msg::StateMeasurement m_;
  msg::RotorCommand cmd_;
  msg::ControllerStatus st_;
  msg::EscTelemetry tel_;
  std::vector<core::RotorReport> reports_;
  core::ControllerOutput out_;
  std::uint64_t tel_time_ns_ = 0;
  TelemetryRule telemetry_rule_;
  bool waiting_for_telemetry_ = false;
  node::Clock::time_point telemetry_deadline_{};
  std::vector<double> cpu_us_, period_us_;  // cpu_us_: the cycles dds::cpu_sampled picks
  std::uint64_t cycles_ = 0;
  node::Clock::time_point last_cycle_{}, last_heard_{};
  std::uint32_t status_seq_ = 0, last_seq_ = 0;
  bool heard_plant_ = false, answered_ = false;
};

// The controller process: runs the node until the plant has ended, `stop` is set, or the
// plant is silent for peer_timeout_s. Returns the exit status (0 done, 3 peer lost).
int run_controller_node(const node::ProcessContext& context);

}  // namespace hil::controller
