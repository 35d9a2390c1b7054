#include "hil/postrun/fly_run.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "hil/launch/in_process.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/postrun/drill_report.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::postrun {

FlownRun fly_prepared_run(const config::RunConfig& rc, const config::AirframeFile& af, bool quiet, bool in_process) {
  FlownRun run;
  run.session = in_process ? launch::run_in_process(rc, quiet) : launch::run_session(rc, af.airframe.n_rotors(), quiet);
  const auto t0 = std::chrono::steady_clock::now();
  run.summary = summarize_run(rc, run.session.exit_reason, run.session.wall_s);
  run.verdict = run.summary["exit_reason"].get<std::string>();
  if (!in_process) std::ofstream(rc.run_dir + "/summary.json") << run.summary.dump(2) << "\n";
  if (!rc.drill.empty()) {
    launch::SessionResult judged = run.session;
    judged.exit_reason = run.verdict;
    run.report = write_drill_report(rc, af, judged);
  }
  if (in_process) {
    // Written last, with what the reports took.
    run.summary["in_process"] = true;
    run.summary["wall_split"] = {{"startup_s", run.session.startup_s},
                                 {"flight_s", run.session.flight_s},
                                 {"report_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    std::ofstream(rc.run_dir + "/summary.json") << run.summary.dump(2) << "\n";
  }
  return run;
}

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

// The thesis flies in free space: the ground plane is put 20 m below the lowest point of the
// manoeuvre.
bool apply_manoeuvre(const std::string& name, config::RunConfig& rc) {
  if (name == "standard") {  // 7.3.1: origin to [15, 10, 20], 25 s
    rc.p0_W_m = Eigen::Vector3d::Zero();
    rc.p_ref_W_m = {15, 10, 20};
    rc.duration_s = 25;
  } else if (name == "complex") {  // 7.3.2: [0, 0, 3] to [50, 50, 3], 30 s
    rc.p0_W_m = {0, 0, 3};
    rc.p_ref_W_m = {50, 50, 3};
    rc.duration_s = 30;
  } else if (name == "reorient") {  // 7.3.3: start rolled 89 deg about x_B, hold the origin, 15 s
    rc.p0_W_m = Eigen::Vector3d::Zero();
    rc.q0_WB = Eigen::Quaterniond(Eigen::AngleAxisd(89 * kDeg, Eigen::Vector3d::UnitX()));
    rc.p_ref_W_m = Eigen::Vector3d::Zero();
    rc.duration_s = 15;
  } else if (name == "hover") {  // hold [0, 0, 1] from there, 10 s
    rc.p0_W_m = {0, 0, 1};
    rc.p_ref_W_m = {0, 0, 1};
    rc.duration_s = 10;
  } else {
    return false;
  }
  rc.ground_z_m = std::min(rc.p0_W_m.z(), rc.p_ref_W_m.z()) - 20.0;
  return true;
}

config::RunConfig drill_run_config(const config::DrillFile& d, const config::AirframeFile& af, std::int64_t seed_override,
                                   bool realtime_anyway, const std::string& can_iface) {
  config::RunConfig rc;
  rc.airframe_path = std::filesystem::absolute(d.airframe).string();
  rc.drill = d.name;
  rc.manoeuvre = "drill";
  rc.wiring = d.wiring;
  rc.time_mode = d.time_mode;
  rc.realtime_override = d.time_mode == config::TimeMode::kRealtime && realtime_anyway;
  rc.duration_s = d.duration_s;
  rc.seed = seed_override >= 0 ? static_cast<std::uint64_t>(seed_override) : d.seed;
  rc.p0_W_m = d.start_W_m;
  rc.p_ref_W_m = d.reference_W_m;
  rc.q_ref_WR = Eigen::AngleAxisd(d.reference_rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(d.reference_rpy_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(d.reference_rpy_deg.x() * kDeg, Eigen::Vector3d::UnitX());
  // Real ground 1 m below the lower of start and reference: a vehicle that falls lands.
  rc.ground_z_m = std::min(d.start_W_m.z(), d.reference_W_m.z()) - 1.0;
  if (d.ideal_sensor) rc.sensor_noise_scale = 0.0;
  if (d.ideal_motors) {
    rc.motor_noise = false;
    rc.motor_quantization_bits = 0;
  }
  rc.faults = d.faults;
  rc.stop_opposite = d.stop_opposite;
  rc.hold_position_on_failure = d.hold_position_on_failure.value_or(af.failsafe.hold_position_on_failure);
  rc.can_iface = can_iface;
  rc.controller_command = d.controller.command;
  rc.controller_version = d.controller.version;
  launch::allow_for_the_sandbox(rc);
  return rc;
}

}  // namespace hil::postrun
