// `hil reproduce`: the seed papers' results recomputed beside the papers' values
// (docs/reproduce.md); the rows live in reproduce/.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hil::cli {

struct ReproduceOptions {
  std::string only;       // --only ID: one row
  bool json = false;      // --json: reproduce.json on stdout too
  bool search = false;    // --search: add the Y-hex gain/delay search row
  bool fast = false;      // --fast: only the analysis and equation rows
  std::string run_dir;    // --run-dir
  std::string runs_root = "runs";
};

void add_reproduce_command(CLI::App& app, ReproduceOptions& o);
int run_reproduce(const ReproduceOptions& o, const std::string& airframes_dir, const std::string& drills_dir);

}  // namespace hil::cli
