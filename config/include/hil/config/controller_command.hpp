// A controller of the user's own in place of hil-controller (docs/controller.md): the command
// the launcher starts as the run's controller node, as given on the command line
// (`--controller CMD`) or in a drill or campaign file (`controller:`).
#pragma once

#include <string>
#include <vector>

namespace hil::config {

struct ControllerCommand {
  std::string command;  // as given, e.g. "./build/my_ctl --gains {run_dir}/gains.txt"; empty: ours
  std::string version;  // what the user says it is (report.json), may be empty
  bool given() const { return !command.empty(); }
};

// The command's words, split as a POSIX shell splits a simple command line (blanks, '...' and
// "..." quotes, backslash escapes; no expansions). Throws ConfigError naming `what` (e.g.
// "--controller" or "drill.yaml:7: field 'controller'") for an empty command or an open quote.
std::vector<std::string> split_command(const std::string& command, const std::string& what);

// The command with its program made absolute: a word with a '/' against `base_dir` (the
// drill file's directory, or the working directory), a bare name looked up in $PATH. Throws
// ConfigError naming `what` and the value when there is no such executable file.
std::string resolve_controller_command(const std::string& command, const std::string& base_dir, const std::string& what);

// `words` with {run_config}, {run_dir} and {domain} replaced by the run's values.
std::vector<std::string> expand_placeholders(std::vector<std::string> words, const std::string& run_config,
                                             const std::string& run_dir, unsigned domain);

}  // namespace hil::config
