#include "drill_command.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include "hil/config/airframe_file.hpp"
#include "hil/config/drill_file.hpp"
#include "hil/launch/domain.hpp"
#include "hil/launch/in_process.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/launch/session.hpp"
#include "hil/postrun/drill_report.hpp"
#include "hil/postrun/fly_run.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::cli {

namespace {

namespace fs = std::filesystem;

int error(const std::string& msg) {
  std::cerr << "hil drill: error: " << msg << "\n";
  return 2;
}

}  // namespace

void add_drill_command(CLI::App& app, DrillOptions& o) {
  CLI::App* cmd =
      app.add_subcommand("drill",
                         "Run a fault drill: fly the drill's airframe (HIL by default: the bridge and a virtual ESC per\n"
                         "rotor on vcan; where the kernel has no SocketCAN they run in the user-mode-Linux sandbox and\n"
                         "the rest on this host), carry out its\n"
                         "fault schedule (rotor, ESC, CAN, process and sensor faults) and report detection latency,\n"
                         "peak position error, recovery time and the verdict (recovered / degraded / lost).\n"
                         "Writes report.json and report.html into the run directory, whose path is the last line.\n"
                         "Drill files: docs/drills.md; shipped drills: drills/.");
  cmd->add_option("drill", o.drill,
                  "Shipped drill name or YAML path (default: tilt-hex-rotor1: Tilt-Hex hovering at\n"
                  "1 m, rotor 1 fails at t = 5 s, 20 s)");
  cmd->add_option("--run-dir", o.run_dir, "Run directory (default runs/<time>-drill-<name>)");
  cmd->add_option("--seed", o.seed, "Seed of the sensor and motor noise (default: the drill file's)");
  cmd->add_flag("--hil{hil},--sil{sil}", o.wiring, "Override the drill file's wiring");
  cmd->add_option("--can-iface", o.can_iface, "SocketCAN interface for HIL (default vcan0)");
  cmd->add_option("--expect", o.expect, "Exit with status 1 unless the verdict is this (recovered, degraded, lost)")
      ->check(CLI::IsMember({"recovered", "degraded", "lost"}));
  cmd->add_flag("--quiet", o.quiet, "No progress line and no table");
  cmd->add_flag("--in-process", o.in_process,
                "Lockstep SIL in this process: the plant, controller and recorder nodes stepped on an in-memory\n"
                "bus and a simulated clock (no DDS, no processes; several times faster). The same run directory,\n"
                "report and recorded samples as the DDS lane; a drill it cannot carry out (HIL, real time,\n"
                "process kills and freezes, CAN faults, --controller, --secure) is refused, naming the fault");
  cmd->add_flag("--realtime-anyway", o.realtime_anyway,
                "A real-time HIL drill in the vcan sandbox (the bus there at about half of real time): run anyway (refused otherwise)");
  add_view_option(cmd, o.view);
  add_secure_options(cmd, o.secure);
  add_controller_options(cmd, o.controller);
  add_esc_wiring_options(cmd, o.escs);
}

namespace {

// --hil / --sil over the drill file's wiring; a fault that needs the bus refuses --sil.
std::string apply_wiring_override(const std::string& wiring, config::DrillFile& d) {
  if (wiring == "hil") d.wiring = config::Wiring::kHil;
  if (wiring != "sil") return "";
  for (const config::Fault& f : d.faults) {
    if (f.needs_can_bus()) {
      return std::string("--sil: the drill's ") + config::to_string(f.kind) + " fault needs the CAN bus (HIL)";
    }
  }
  d.wiring = config::Wiring::kSil;
  return "";
}

// Flies the drill in its run directory and reports; the exit status.
int fly_drill(const DrillOptions& o, const config::RunConfig& rc, const config::AirframeFile& af) {
  std::cerr << "hil drill: " << rc.drill << ": " << af.airframe.name << ", " << config::to_string(rc.wiring)
            << (rc.wiring == config::Wiring::kHil ? " on " + rc.can_iface : "") << ", " << config::to_string(rc.time_mode) << ", "
            << rc.duration_s << " s, " << rc.faults.size() << " fault(s), "
            << (o.in_process ? std::string("in process") : "DDS domain " + std::to_string(rc.domain_id))
            << (std::getenv("HIL_SANDBOX") ? ", in the vcan sandbox" : "")
            << (rc.controller_command.empty() ? "" : ", controller " + rc.controller_command) << "\n";
  // The summary's verdict judges the report: real time not held, or a log that lost most of
  // a topic, is not a completed run (the report says so and the exit status is 3).
  const postrun::FlownRun run = postrun::fly_prepared_run(rc, af, o.quiet, o.in_process);
  const launch::SessionResult& session = run.session;
  const nlohmann::json& report = run.report;
  if (!o.quiet) {
    std::cerr << postrun::drill_report_text(report);
    std::cerr << "  " << run.summary.value("sim_s", 0.0) << " s simulated in " << run.summary.value("wall_s", 0.0)
              << " s wall; report: " << rc.run_dir << "/report.html\n";
  }
  std::cout << rc.run_dir << "\n";
  if (session.exit_reason == "interrupted") return 130;
  if (run.verdict != session.exit_reason) {
    std::cerr << "hil drill: " << run.verdict << "\n";
    return 3;
  }
  if (!o.expect.empty() && report["verdict"] != o.expect) {
    std::cerr << "hil drill: verdict " << report["verdict"].get<std::string>() << ", expected " << o.expect << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int run_drill(const DrillOptions& o, const std::string& airframes_dir, const std::string& drills_dir) {
  config::DrillFile d;
  config::AirframeFile af;
  try {
    d = config::load_drill_file(config::resolve_drill(o.drill, drills_dir), airframes_dir);
    af = config::load_airframe_file(d.airframe);
  } catch (const config::ConfigError& e) {
    return error(e.what());
  }
  if (const std::string why = apply_wiring_override(o.wiring, d); !why.empty()) return error(why);
  if (const std::string why = apply_controller_option(o.controller, d.controller); !why.empty()) return error(why);
  const bool realtime = d.time_mode == config::TimeMode::kRealtime;
  if (const std::string why = launch::realtime_hil_refusal(realtime, d.wiring == config::Wiring::kHil, o.realtime_anyway);
      !why.empty()) {
    return error(why);
  }
  if (const std::string why = launch::cannot_hover(af, d.airframe); !why.empty()) return error(why);
  config::RunConfig rc = postrun::drill_run_config(d, af, o.seed, o.realtime_anyway, o.can_iface);
  if (const std::string why = apply_esc_wiring_option(o.escs, af.airframe.n_rotors(), rc); !why.empty()) return error(why);
  if (o.in_process) {
    if (o.view.on) return error("--view: not with --in-process (drop --in-process to watch a drill live)");
    if (o.secure.on) return error(d.name + ": --in-process cannot carry out DDS Security (--secure): drop --in-process");
    if (const std::string why = launch::in_process_refusal(rc); !why.empty()) return error(d.name + ": " + why);
  }
  if (d.wiring == config::Wiring::kHil && launch::needs_vcan_sandbox())
    return run_in_vcan_sandbox(o.view, o.argv, o.can_iface, o.run_dir, o.runs_root, "drill-" + d.name, "hil drill");

  if (const std::string why = apply_secure_run(o.secure, rc); !why.empty()) return error(why);
  std::string claim_error;
  // In process there is no DDS: no domain to claim (-1: nothing to release).
  const int domain_lock = o.in_process ? -1 : launch::claim_domain(rc.domain_id, claim_error);
  if (domain_lock < 0 && !o.in_process) return error(claim_error);
  if (const std::string e = launch::make_run_dir(o.run_dir, o.runs_root, "drill-" + d.name, rc.run_dir); !e.empty())
    return error(e);
  std::unique_ptr<view::ViewServer> view;
  if (o.view.on && !(view = start_live_view(o.view, rc.run_dir, "hil drill"))) {
    std::filesystem::remove(rc.run_dir);  // still empty
    if (domain_lock >= 0) close(domain_lock);
    return 2;
  }
  std::filesystem::copy_file(d.source, rc.run_dir + "/drill.yaml", fs::copy_options::overwrite_existing);
  config::save_run_config(rc, rc.run_dir + "/config.yaml");  // last: the view starts on it
  const int status = fly_drill(o, rc, af);
  if (domain_lock >= 0) close(domain_lock);
  if (view && o.view.linger && status != 130) serve_until_interrupted(*view, "hil drill");
  return status;
}

}  // namespace hil::cli
