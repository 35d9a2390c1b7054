// `hil analyze`: the actuation analysis of an airframe, as text, JSON or a sweep table.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace hil::cli {

struct AnalyzeOptions {
  std::string airframe;   // name or path
  std::vector<int> lose;  // 1-based
  bool pairs = false;
  bool json = false;
  std::string family;            // sweep mode when set
  std::string sweep;             // "beta=-60:60:5"
  std::string base;              // airframe whose other parameters the sweep keeps
  std::vector<std::string> set;  // "alpha=35" generator parameters for the sweep
  std::string csv;               // sweep CSV path
};

void add_analyze_command(CLI::App& app, AnalyzeOptions& opts);

// Returns the process exit code; errors go to stderr.
int run_analyze(const AnalyzeOptions& opts, const std::string& airframes_dir);

}  // namespace hil::cli
