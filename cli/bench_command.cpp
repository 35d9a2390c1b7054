#include "bench_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "fly_command.hpp"
#include "hil/dds/latency.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/postrun/run_summary.hpp"

namespace hil::cli {

void add_bench_command(CLI::App& app, BenchOptions& o) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print numbers");
  bench->require_subcommand(1);
  CLI::App* loop = bench->add_subcommand("loop",
                                         "Lockstep SIL chain: real-time factor, control cycles/s, DDS one-hop latency p50/p99,\n"
                                         "CPU per cycle of plant and controller, and the rest (DDS and waiting) per tick.");
  loop->add_option("--airframe", o.airframe, "Airframe to hover (default tilt-hex)");
  loop->add_option("--duration", o.duration_s, "Simulated seconds (default 10)");
  loop->add_option("--dds-samples", o.dds_samples, "Round trips for the latency measurement (default 2000)");
  loop->add_option("--json", o.json_path, "Also write the figures as one JSON object to this file");
  loop->add_option("--view", o.view_port,
                   "Serve the live view of the recorded run on this port (0: any), to measure it with a browser attached");
  add_secure_options(loop, o.secure);
  loop->add_flag("--in-process", o.in_process,
                 "The in-process lane (hil fly --in-process): the same nodes on an in-memory bus and a simulated\n"
                 "clock; no DDS figures");
  loop->add_option("--runs", o.runs, "Hovers of each kind, the median printed (default 1; 5 with --in-process)")
      ->check(CLI::Range(1, 101));
  loop->callback([&o] { o.what = "loop"; });
  CLI::App* can =
      bench->add_subcommand("can",
                            "Lockstep HIL hover over DroneCAN (in the vcan sandbox when this kernel has no SocketCAN):\n"
                            "command-to-telemetry latency over the bus (bridge -> ESC -> bridge) p50/p99, frames/s the\n"
                            "bridge sustains, bus load of the default configuration, and the real-time factor.");
  can->add_option("--airframe", o.airframe, "Airframe to hover (default tilt-hex)");
  can->add_option("--duration", o.duration_s, "Simulated seconds (default 10; 2 is plenty in the sandbox)");
  can->add_option("--json", o.json_path, "Also write the figures as one JSON object to this file");
  can->callback([&o] { o.what = "can"; });
}

namespace {

// --json FILE: the figures as one JSON object; false (after saying why) when it cannot be written.
bool write_json(const BenchOptions& o, const nlohmann::json& j) {
  if (o.json_path.empty()) return true;
  std::ofstream out(o.json_path);
  out << j.dump(2) << "\n";
  if (out) return true;
  std::cerr << "hil bench: error: cannot write " << o.json_path << "\n";
  return false;
}

// A quiet lockstep hover of `o.airframe` in a scratch run directory; its summary.json.
bool hover_once(const BenchOptions& o, const std::string& airframes_dir, bool hil, bool record, nlohmann::json& summary,
                bool in_process = false) {
  const std::string run_dir = (std::filesystem::temp_directory_path() /
                               ("hil-bench-" + std::to_string(getpid()) + (hil ? "-hil" : "") + (record ? "" : "-norec")))
                                  .string();
  std::filesystem::remove_all(run_dir);
  FlyOptions fly;
  fly.airframe = o.airframe;
  fly.manoeuvre = "hover";
  fly.duration_s = o.duration_s;
  fly.run_dir = run_dir;
  fly.quiet = true;
  fly.hil = hil;
  fly.no_record = !record;
  fly.secure = o.secure;
  fly.in_process = in_process;
  if (record && o.view_port >= 0) fly.view = {true, o.view_port, /*linger=*/false};
  std::streambuf* saved = std::cout.rdbuf(nullptr);  // fly prints its run dir on stdout
  const int code = run_fly(fly, airframes_dir);
  std::cout.rdbuf(saved);
  if (code != 0) {
    std::cerr << "hil bench: error: the benchmark run failed (status " << code << "), see " << run_dir << "\n";
    return false;
  }
  std::ifstream(run_dir + "/summary.json") >> summary;
  std::filesystem::remove_all(run_dir);
  return true;
}

// `runs` hovers; the summary of the median one by real-time factor.
bool median_hover(const BenchOptions& o, const std::string& airframes_dir, bool record, int runs, nlohmann::json& summary,
                  std::vector<double>& factors) {
  std::vector<nlohmann::json> all;
  for (int i = 0; i < runs; ++i) {
    nlohmann::json s;
    if (!hover_once(o, airframes_dir, false, record, s, o.in_process)) return false;
    all.push_back(s);
  }
  std::sort(all.begin(), all.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["realtime_factor"].get<double>() < b["realtime_factor"].get<double>();
  });
  for (const nlohmann::json& s : all) factors.push_back(s["realtime_factor"].get<double>());
  summary = all[all.size() / 2];
  return true;
}

// --in-process: the in-process lane's loop, medians of o.runs hovers (recorded and not).
int run_bench_in_process(const BenchOptions& o, const std::string& airframes_dir) {
  const int runs = o.runs > 0 ? o.runs : 5;
  nlohmann::json s, bare;
  std::vector<double> factors, bare_factors;
  if (!median_hover(o, airframes_dir, true, runs, s, factors) || !median_hover(o, airframes_dir, false, runs, bare, bare_factors))
    return 3;
  const double wall = s["wall_s"].get<double>(), sim = s["sim_s"].get<double>();
  const double ticks = sim * 500.0;
  const double wall_us_per_tick = 1e6 * wall / ticks;
  const double bare_us_per_tick = 1e6 * bare["wall_s"].get<double>() / (bare["sim_s"].get<double>() * 500.0);
  const double plant_us = s["plant_cpu_us_per_tick"].get<double>();
  const double ctl_us = s["controller_cpu_us_per_cycle"].get<double>();
  std::string all;
  for (double f : factors) all += (all.empty() ? "" : " ") + postrun::fmt("%.0f", f);
  std::printf("hil bench loop --in-process: %s hover, lockstep SIL in one process, %.0f s simulated, median of %d runs\n",
              o.airframe.c_str(), sim, runs);
  std::printf("  real-time factor             %8.1f  (target >= 100, recording every topic; runs: %s)\n",
              s["realtime_factor"].get<double>(), all.c_str());
  std::printf("    without the ground station %8.1f  (no run log: what recording costs)\n",
              bare["realtime_factor"].get<double>());
  std::printf("  control cycles per second    %8.0f\n", ticks / wall);
  std::printf("  wall time per control tick   %8.1f us\n", wall_us_per_tick);
  std::printf("    plant CPU per tick         %8.1f us  (motors, Bullet, sensor, 3 publishes)\n", plant_us);
  std::printf("    controller CPU per cycle   %8.1f us  (control law + 2 publishes)\n", ctl_us);
  std::printf("    rest: recorder, stepping   %8.1f us  (without the recorder: %.1f us per tick in all)\n",
              std::max(0.0, wall_us_per_tick - plant_us - ctl_us), bare_us_per_tick);
  const nlohmann::json j = {{"benchmark", "loop"},
                            {"in_process", true},
                            {"airframe", o.airframe},
                            {"runs", runs},
                            {"realtime_factor", s["realtime_factor"]},
                            {"realtime_factors", factors},
                            {"realtime_factor_without_ground_station", bare["realtime_factor"]},
                            {"wall_s", wall},
                            {"sim_s", sim},
                            {"control_cycles_per_s", ticks / wall},
                            {"wall_us_per_tick", wall_us_per_tick},
                            {"wall_us_per_tick_without_ground_station", bare_us_per_tick},
                            {"plant_cpu_us_per_tick", plant_us},
                            {"controller_cpu_us_per_cycle", ctl_us}};
  return write_json(o, j) ? 0 : 3;
}

int run_bench_can(const BenchOptions& o, const std::string& airframes_dir) {
  if (launch::reexec_in_vcan_sandbox(o.argv, "vcan0")) return 3;
  nlohmann::json s;
  if (!hover_once(o, airframes_dir, true, true, s)) return 3;
  const nlohmann::json& c = s["can"];
  const bool inside = std::getenv("HIL_SANDBOX") != nullptr;  // the whole session in the sandbox
  const bool segment = !inside && launch::hil_placement() == launch::HilPlacement::kCanSegment;
  const char* where = inside    ? "every node in the user-mode-Linux sandbox: one CPU, ~40 us syscalls"
                      : segment ? "bridge and ESCs in the user-mode-Linux sandbox, the rest on this host"
                                : "native";
  std::printf("hil bench can: %s hover, lockstep HIL over DroneCAN on vcan0 (%s), %.0f s simulated\n", o.airframe.c_str(), where,
              s["sim_s"].get<double>());
  std::printf("  command -> telemetry over the bus p50  %8.0f us  (bridge -> ESCs -> bridge, ticks with Status due)\n",
              c.value("command_to_telemetry_us_p50", 0.0));
  std::printf("  command -> telemetry over the bus p99  %8.0f us\n", c.value("command_to_telemetry_us_p99", 0.0));
  std::printf("  frames per wall second on the bus      %8.0f\n", c.value("bus_frames_per_wall_s", 0.0));
  std::printf("  vehicle bus load, default configuration %7.1f %% of 1 Mbit/s (%.0f frames per simulated s)\n",
              100.0 * c.value("vehicle_bus_load_per_sim_s", 0.0), c.value("vehicle_frames_per_sim_s", 0.0));
  std::printf("  real-time factor                       %8.3f  (sandbox target >= 0.5)\n", s["realtime_factor"].get<double>());
  // Where one 2 ms control tick's wall time goes: the host's two nodes, and the rest.
  const double wall_us_per_tick = 1e6 * s["wall_s"].get<double>() / (s["sim_s"].get<double>() * 500.0);
  const double plant_us = s["plant_cpu_us_per_tick"].get<double>();
  const double ctl_us = s["controller_cpu_us_per_cycle"].get<double>();
  std::printf("  wall time per control tick             %8.0f us\n", wall_us_per_tick);
  std::printf("    plant CPU per tick                   %8.0f us\n", plant_us);
  std::printf("    controller CPU per cycle             %8.0f us\n", ctl_us);
  std::printf("    rest: DDS, bridge, bus, ESCs         %8.0f us\n", std::max(0.0, wall_us_per_tick - plant_us - ctl_us));
  const nlohmann::json j = {{"benchmark", "can"},
                            {"airframe", o.airframe},
                            {"sandbox", inside || segment},
                            {"placement", where},
                            {"realtime_factor", s["realtime_factor"]},
                            {"wall_s", s["wall_s"]},
                            {"sim_s", s["sim_s"]},
                            {"command_to_telemetry_us_p50", c.value("command_to_telemetry_us_p50", 0.0)},
                            {"command_to_telemetry_us_p99", c.value("command_to_telemetry_us_p99", 0.0)},
                            {"bus_frames_per_wall_s", c.value("bus_frames_per_wall_s", 0.0)},
                            {"vehicle_bus_load_per_sim_s", c.value("vehicle_bus_load_per_sim_s", 0.0)},
                            {"wall_us_per_tick", wall_us_per_tick},
                            {"plant_cpu_us_per_tick", plant_us},
                            {"controller_cpu_us_per_cycle", ctl_us}};
  return write_json(o, j) ? 0 : 3;
}

}  // namespace

int run_bench(const BenchOptions& o, const std::string& airframes_dir) {
  if (o.what == "can") return run_bench_can(o, airframes_dir);
  if (o.in_process) return run_bench_in_process(o, airframes_dir);
  // 1. DDS between two processes, before this process creates its own participants.
  const std::uint32_t domain = 201 + static_cast<std::uint32_t>(getpid() % 30);
  const dds::RoundTrip rt = dds::measure_round_trip(domain, o.dds_samples);
  if (!rt.error.empty() || rt.rtt_us.empty()) {
    std::cerr << "hil bench: error: DDS round trip: " << rt.error << "\n";
    return 3;
  }
  auto pct = [&](double q) { return rt.rtt_us[static_cast<size_t>(q * static_cast<double>(rt.rtt_us.size() - 1))]; };

  // 2. The real chain: hil fly in lockstep, quiet, in scratch run directories; once as
  //    flown (with the ground station recording every topic) and once without recorder.
  nlohmann::json s, bare;
  std::vector<double> factors, bare_factors;
  const int runs = o.runs > 0 ? o.runs : 1;
  if (!median_hover(o, airframes_dir, true, runs, s, factors) || !median_hover(o, airframes_dir, false, runs, bare, bare_factors))
    return 3;
  const double wall = s["wall_s"].get<double>(), sim = s["sim_s"].get<double>();
  const double ticks = sim * 500.0;
  const double wall_us_per_tick = 1e6 * wall / ticks;
  const double plant_us = s["plant_cpu_us_per_tick"].get<double>();
  const double ctl_us = s["controller_cpu_us_per_cycle"].get<double>();

  std::printf("hil bench loop: %s hover, lockstep SIL, %.0f s simulated, 500 Hz control, 2 kHz physics%s%s\n", o.airframe.c_str(),
              sim, o.secure.on ? ", DDS Security (authenticated, encrypted)" : "",
              runs > 1 ? (", median of " + std::to_string(runs) + " runs").c_str() : "");
  std::printf("  real-time factor             %8.2f  (target >= 20, recording every topic)\n", s["realtime_factor"].get<double>());
  std::printf("    without the ground station %8.2f  (no run log: what recording costs)\n",
              bare["realtime_factor"].get<double>());
  std::printf("  control cycles per second    %8.0f\n", ticks / wall);
  std::printf("  DDS one-hop latency p50      %8.1f us  (round trip / 2, %d samples)\n", pct(0.5) / 2, o.dds_samples);
  std::printf("  DDS one-hop latency p99      %8.1f us\n", pct(0.99) / 2);
  std::printf("  wall time per control tick   %8.1f us\n", wall_us_per_tick);
  std::printf("    plant CPU per tick         %8.1f us  (motors, Bullet, sensor, 3 publishes)\n", plant_us);
  std::printf("    controller CPU per cycle   %8.1f us  (control law + 2 publishes)\n", ctl_us);
  std::printf("    rest: DDS delivery, wake-ups, ground station %6.1f us\n", std::max(0.0, wall_us_per_tick - plant_us - ctl_us));
  std::printf("  ground station CPU per tick  %8.1f us  (the recorder: DDS, run log, compression)\n",
              s.value("ground_station_cpu_us_per_tick", 0.0));
  const nlohmann::json j = {{"benchmark", "loop"},
                            {"airframe", o.airframe},
                            {"secure", o.secure.on},
                            {"realtime_factor", s["realtime_factor"]},
                            {"realtime_factor_without_ground_station", bare["realtime_factor"]},
                            {"wall_s", wall},
                            {"sim_s", sim},
                            {"control_cycles_per_s", ticks / wall},
                            {"dds_one_hop_latency_us_p50", pct(0.5) / 2},
                            {"dds_one_hop_latency_us_p99", pct(0.99) / 2},
                            {"wall_us_per_tick", wall_us_per_tick},
                            {"plant_cpu_us_per_tick", plant_us},
                            {"controller_cpu_us_per_cycle", ctl_us},
                            {"ground_station_cpu_us_per_tick", s.value("ground_station_cpu_us_per_tick", 0.0)}};
  return write_json(o, j) ? 0 : 3;
}

}  // namespace hil::cli
