// `hil log`: inspect run logs. Subcommands: info (summary), events (list), export (CSV).
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <ostream>
#include <string>

namespace hil::cli {

struct LogOptions {
  std::string action;  // "info", "events" or "export": set by the subcommand parsed
  std::string file;
  std::size_t max_events = 20;  // info: events listed
  std::size_t events_max = 0;   // events: events listed, 0 = all
  std::string topic;            // export
  bool csv = false;             // export: decoded columns (the default)
  bool raw = false;             // export: serialized payload in hex
  bool candump = false;         // export: hil/can_frames as a candump -L log (canplayer replays it)
  std::string out_path;         // export: default stdout
};

void add_log_command(CLI::App& app, LogOptions& opts);

// Returns the process exit code (2 for a bad file, not a run log, unknown topic/type).
int run_log(const LogOptions& opts);
int run_log(const LogOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace hil::cli
