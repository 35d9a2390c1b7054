// `hil bench loop` and `hil bench can`: speed of the lockstep SIL chain and of HIL over
// DroneCAN on this machine, with where the time goes; `--json FILE` writes the figures.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "security_command.hpp"

namespace hil::cli {

struct BenchOptions {
  std::string what;  // "loop"
  std::string airframe = "tilt-hex";
  double duration_s = 10.0;
  int dds_samples = 2000;
  std::string json_path;          // --json FILE: the figures as one JSON object
  int view_port = -1;             // --view PORT (loop): the recorded run served live; -1: none
  SecureRun secure;               // --secure (loop): what DDS Security costs
  bool in_process = false;        // --in-process (loop): the in-process lane, no DDS
  int runs = 0;                   // --runs (loop): hovers, the median reported; 0: 1 over DDS, 5 in process
  std::vector<std::string> argv;  // to re-run `bench can` inside the vcan sandbox
};

void add_bench_command(CLI::App& app, BenchOptions& opts);
int run_bench(const BenchOptions& opts, const std::string& airframes_dir);

}  // namespace hil::cli
