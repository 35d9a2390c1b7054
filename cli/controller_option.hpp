// --controller CMD [--controller-version V] of fly, drill and campaign: a controller of the
// user's own flies the run instead of hil-controller (docs/controller.md).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "hil/config/airframe_file.hpp"
#include "hil/config/controller_command.hpp"

namespace hil::cli {

struct ControllerOption {
  std::string command, version;
};

inline void add_controller_options(CLI::App* cmd, ControllerOption& o) {
  cmd->add_option("--controller", o.command,
                  "Your own controller instead of hil-controller: the command that starts it (one string; its\n"
                  "program a path or a name in $PATH; {run_config}, {run_dir}, {domain} are filled in). What it\n"
                  "must read and write, and the environment it gets: docs/controller.md");
  cmd->add_option("--controller-version", o.version, "The version of --controller's controller, for the report");
}

// The option over `into` (a drill or campaign file's `controller:`), resolved against the
// working directory: "" or what is wrong, naming the option and the value.
inline std::string apply_controller_option(const ControllerOption& o, config::ControllerCommand& into) {
  if (o.command.empty()) {
    if (!o.version.empty() && !into.given()) return "--controller-version needs --controller (or controller: in the file)";
    if (!o.version.empty()) into.version = o.version;
    return "";
  }
  try {
    into.command = config::resolve_controller_command(o.command, std::filesystem::current_path().string(), "--controller");
  } catch (const config::ConfigError& e) {
    return std::string(e.what()) + " (docs/controller.md)";
  }
  into.version = o.version;
  return "";
}

}  // namespace hil::cli
