#include "fly_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include "hil/config/airframe_file.hpp"
#include "hil/config/run_config.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/in_process.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/launch/session.hpp"
#include "hil/postrun/fly_run.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

int error(const std::string& msg) {
  std::cerr << "hil fly: error: " << msg << "\n";
  return 2;
}

Eigen::Quaterniond rpy(double roll_deg, double pitch_deg, double yaw_deg) {
  return Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitX());
}

// Which nodes run, where and how: the wiring, the recorder, DDS Security, the nodes started
// by hand and this host's DDS profile, the models' idealisations. "" or what is wrong.
std::string apply_nodes(const FlyOptions& o, config::RunConfig& rc) {
  rc.ground_station = !o.no_record;
  rc.wiring = o.hil ? config::Wiring::kHil : config::Wiring::kSil;
  if (const std::string why = apply_secure_run(o.secure, rc); !why.empty()) return why;
  config::ControllerCommand controller;
  if (const std::string why = apply_controller_option(o.controller, controller); !why.empty()) return why;
  if (controller.given() && std::find(o.remote.begin(), o.remote.end(), "controller") != o.remote.end())
    return "--controller and --remote controller exclude each other";
  rc.controller_command = controller.command;
  rc.controller_version = controller.version;
  rc.remote_nodes = o.remote;
  if (!o.remote.empty()) rc.ready_timeout_s = std::max(rc.ready_timeout_s, 600.0);  // people start them
  if (!o.profile.empty()) {
    if (!fs::is_regular_file(o.profile)) return "--profile " + o.profile + ": no such file";
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", fs::absolute(o.profile).c_str(), 1);  // the nodes inherit it
  }
  launch::allow_for_the_sandbox(rc);
  rc.can_iface = o.can_iface;
  if (o.ideal_sensor) rc.sensor_noise_scale = 0.0;
  if (o.ideal_motors) {
    rc.motor_noise = false;
    rc.motor_quantization_bits = 0;
  }
  return "";
}

}  // namespace

void add_fly_command(CLI::App& app, FlyOptions& o) {
  CLI::App* cmd =
      app.add_subcommand("fly",
                         "Fly an airframe in closed loop: hil-plant (Bullet), hil-controller (thesis ch. 5) and\n"
                         "hil-ground-station run as separate processes over DDS (SIL wiring). Writes a run directory\n"
                         "(config.yaml, run.hlog, summary.json, node logs) and prints its path as the last line.");
  cmd->add_option("airframe", o.airframe, "Shipped airframe name or YAML path")->required();
  cmd->add_option("--manoeuvre", o.manoeuvre,
                  "standard ([0,0,0] to [15,10,20], 25 s), complex ([0,0,3] to [50,50,3], 30 s),\n"
                  "reorient (start rolled 89 deg, hold the origin, 15 s), hover ([0,0,1], 10 s)");
  cmd->add_option("--to", o.to, "Hover target x,y,z [m] (start at the origin)")->delimiter(',')->expected(3);
  cmd->add_option("--roll", o.roll_deg, "Reference roll [deg] (held by fully actuated airframes)");
  cmd->add_option("--pitch", o.pitch_deg, "Reference pitch [deg]");
  cmd->add_option("--yaw", o.yaw_deg, "Reference yaw (heading) [deg]");
  cmd->add_option("--duration", o.duration_s, "Simulated duration [s] (default: the manoeuvre's, 10 s for --to)");
  cmd->add_flag("--lockstep", o.lockstep, "Deterministic lockstep (default): the plant owns time");
  cmd->add_flag("--realtime", o.realtime,
                "Run at wall-clock pace; every late tick is counted, and a run past the tolerance (README\n"
                "'Real time') ends with exit status 3, 'real time not held'");
  cmd->add_flag("--realtime-anyway", o.realtime_anyway,
                "With --realtime --hil in the vcan sandbox (the bus there at about half of real time): run anyway (refused otherwise)");
  cmd->add_option("--seed", o.seed, "Seed of the sensor and motor noise (default 1)");
  cmd->add_option("--domain", o.domain, "DDS domain id 0-232 (default: a free id, claimed for the run)");
  cmd->add_option("--run-dir", o.run_dir, "Run directory (default runs/<time>-<airframe>-<manoeuvre>)");
  cmd->add_flag("--ideal-sensor", o.ideal_sensor, "Noise-free measurement (still 100 Hz, 12 ms late)");
  cmd->add_flag("--ideal-motors", o.ideal_motors, "No motor noise or setpoint quantisation");
  cmd->add_flag("--quiet", o.quiet, "No progress line");
  cmd->add_flag("--hil", o.hil,
                "HIL wiring: controller -> hil-can-bridge -> DroneCAN on --can-iface -> one hil-virtual-esc\n"
                "per rotor; the plant flies on the speeds the ESCs report. Without SocketCAN on this\n"
                "kernel the whole session runs in the user-mode-Linux vcan sandbox (sandbox/)");
  cmd->add_flag("--sil", o.sil, "SIL wiring (default): the plant runs the motor models itself");
  cmd->add_option("--can-iface", o.can_iface, "SocketCAN interface for --hil (default vcan0; a real can0 drives real ESCs)");
  cmd->add_flag("--no-record", o.no_record, "Run without the ground station (no run log; for benchmarks)");
  cmd->add_flag("--in-process", o.in_process,
                "Lockstep SIL in this process: the plant, controller and recorder nodes stepped on an in-memory\n"
                "bus and a simulated clock (no DDS, no processes; several times faster). The same run directory\n"
                "and the same recorded samples as the DDS lane; refused (saying why) for HIL, real time, process\n"
                "and CAN faults, --controller, --remote and --secure");
  add_view_option(cmd, o.view);
  add_secure_options(cmd, o.secure);
  add_controller_options(cmd, o.controller);
  add_esc_wiring_options(cmd, o.escs);
  cmd->add_option("--remote", o.remote,
                  "Nodes not to start here (comma-separated: controller, can_bridge, ground_station): started by\n"
                  "hand with `hil node NAME --config RUN/config.yaml`, here or on other hosts (docs/multi-host.md);\n"
                  "the run waits up to 600 s for them")
      ->delimiter(',')
      ->check(CLI::IsMember({"controller", "can_bridge", "ground_station"}));
  cmd->add_option("--profile", o.profile,
                  "Fast DDS profile of the nodes started here (default: $FASTRTPS_DEFAULT_PROFILES_FILE, else the\n"
                  "loopback-only dds/loopback_profile.xml); for several hosts see dds/network_profile.xml");
}

int run_fly(const FlyOptions& o, const std::string& airframes_dir) {
  config::RunConfig rc;
  config::AirframeFile af;
  try {
    rc.airframe_path = fs::absolute(config::resolve_airframe(o.airframe, airframes_dir)).string();
    af = config::load_airframe_file(rc.airframe_path);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  }
  if (o.realtime && o.lockstep) return error("--lockstep and --realtime exclude each other");
  if (o.hil && o.sil) return error("--hil and --sil exclude each other");
  if (const std::string why = launch::realtime_hil_refusal(o.realtime, o.hil, o.realtime_anyway); !why.empty()) return error(why);
  if (o.manoeuvre.empty() == o.to.empty()) return error("give one of --manoeuvre NAME or --to x,y,z");
  if (!o.manoeuvre.empty()) {
    if (!postrun::apply_manoeuvre(o.manoeuvre, rc))
      return error("unknown manoeuvre '" + o.manoeuvre + "' (standard, complex, reorient, hover)");
    rc.manoeuvre = o.manoeuvre;
  } else {
    rc.p_ref_W_m = {o.to[0], o.to[1], o.to[2]};
    rc.duration_s = 10;
    rc.ground_z_m = std::min(0.0, rc.p_ref_W_m.z()) - 1.0;
    rc.manoeuvre = "to";
  }
  rc.q_ref_WR = rpy(o.roll_deg, o.pitch_deg, o.yaw_deg);
  if (o.duration_s < 0 || !std::isfinite(o.duration_s)) return error("--duration must be > 0");
  if (o.duration_s > 0) rc.duration_s = o.duration_s;
  rc.time_mode = o.realtime ? config::TimeMode::kRealtime : config::TimeMode::kLockstep;
  rc.realtime_override = o.realtime && o.realtime_anyway;
  rc.seed = o.seed;
  if (o.domain > 232) return error("--domain " + std::to_string(o.domain) + ": DDS domain ids are 0-232");
  if (o.view.on && o.no_record) return error("--view shows what the ground station records: not with --no-record");
  const std::string stem = af.airframe.name + "-" + rc.manoeuvre;
  if (o.in_process && o.view.on) return error("--view: not with --in-process (drop --in-process to watch a run live)");
  if (o.hil && launch::needs_vcan_sandbox() && !o.in_process)
    return run_in_vcan_sandbox(o.view, o.argv, o.can_iface, o.run_dir, o.runs_root, stem, "hil fly");
  int domain_lock = -1;
  std::string claim_error;
  if (o.domain >= 0 || o.in_process) {  // in process: no DDS, no domain to claim
    rc.domain_id = static_cast<std::uint32_t>(std::max(o.domain, 0));
  } else if ((domain_lock = launch::claim_domain(rc.domain_id, claim_error)) < 0) {
    return error(claim_error);
  }
  if (const std::string why = apply_nodes(o, rc); !why.empty()) return error(why);
  if (const std::string why = apply_esc_wiring_option(o.escs, af.airframe.n_rotors(), rc); !why.empty()) return error(why);
  if (o.in_process) {
    if (const std::string why = launch::in_process_refusal(rc); !why.empty()) return error(why);
  }
  if (const std::string why = launch::cannot_hover(af, o.airframe); !why.empty()) return error(why);

  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, stem, rc.run_dir); !e.empty()) return error(e);
  std::unique_ptr<view::ViewServer> view;
  if (o.view.on && !(view = start_live_view(o.view, rc.run_dir, "hil fly"))) {
    fs::remove(rc.run_dir);  // still empty
    return 2;
  }
  config::save_run_config(rc, rc.run_dir + "/config.yaml");

  std::cerr << "hil fly: " << af.airframe.name << ", " << rc.manoeuvre << ", " << config::to_string(rc.time_mode)
            << (o.hil ? ", HIL on " + rc.can_iface : std::string(", SIL")) << ", " << rc.duration_s << " s, "
            << (o.in_process ? std::string("in process") : "DDS domain " + std::to_string(rc.domain_id))
            << (rc.controller_command.empty() ? "" : ", controller " + rc.controller_command) << "\n";

  const postrun::FlownRun run = postrun::fly_prepared_run(rc, af, o.quiet, o.in_process);
  const std::string& exit_reason = run.session.exit_reason;  // of the processes
  if (!o.quiet) std::cerr << postrun::summary_text(run.summary);
  // The summary's verdict: a run that did not hold real time or lost its log is not completed.
  const std::string& verdict = run.verdict;
  if (o.quiet && verdict != exit_reason) std::cerr << "hil fly: " << verdict << "\n";
  std::cout << rc.run_dir << "\n";
  if (domain_lock >= 0) close(domain_lock);
  if (view && o.view.linger && verdict != "interrupted") serve_until_interrupted(*view, "hil fly");
  if (verdict == "completed") return 0;
  return verdict == "interrupted" ? 130 : 3;
}

}  // namespace hil::cli
