// `hil security init|issue|revoke|check`: the DDS Security directory (docs/security.md);
// and the --secure option of the commands that start a run.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"

namespace hil::cli {

inline constexpr const char* kDefaultSecurityDir = "hil-security";

struct SecurityOptions {
  std::string dir = kDefaultSecurityDir;
  std::string name;  // issue, revoke
  int days = 365;
  std::vector<std::string> publish, subscribe;  // issue: an identity of your own
};
void add_security_command(CLI::App& app, SecurityOptions& o);
int run_security(const CLI::App& app, const SecurityOptions& o);

// --secure [--security-dir DIR] of fly, drill, campaign and replay.
struct SecureRun {
  bool on = false;
  std::string dir = kDefaultSecurityDir;
  // The options to hand on to a `hil drill` of a campaign ({} when off).
  std::vector<std::string> drill_args() const;
  // `dir` made absolute into `out`; "" or why it is no security directory.
  std::string absolute_dir(std::string& out) const;
};
void add_secure_options(CLI::App* cmd, SecureRun& s);
// Sets rc.security_dir (absolute) and checks the files of every node of the run: "" or
// what is wrong, naming the file.
std::string apply_secure_run(const SecureRun& s, config::RunConfig& rc);

}  // namespace hil::cli
