#include "security_command.hpp"

#include <filesystem>
#include <iostream>

#include "hil/launch/security_dir.hpp"

namespace hil::cli {

namespace fs = std::filesystem;

void add_security_command(CLI::App& app, SecurityOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "security",
      "DDS Security for runs with --secure (docs/security.md): a certificate authority, one identity per\n"
      "node (certificate, key, permissions to publish only the topics it owns) and the governance\n"
      "(authenticated participants only, everything encrypted), made with OpenSSL.");
  cmd->require_subcommand(1);
  CLI::App* init = cmd->add_subcommand("init", "Make a security directory: the CA and every identity of a run");
  init->add_option("dir", o.dir, std::string("Directory (default ") + kDefaultSecurityDir + ")");
  init->add_option("--days", o.days, "Validity of the CA, the certificates and the permissions (default 365)")->check(CLI::Range(1, 36500));
  CLI::App* issue = cmd->add_subcommand(
      "issue", "A new key, certificate and permissions for one identity (rotation), or an identity of your own");
  issue->add_option("dir", o.dir, "Security directory")->required();
  issue->add_option("name", o.name, "Identity (plant, controller, can_bridge, ground_station, replay, or your own)")->required();
  issue->add_option("--days", o.days, "Validity (default 365)")->check(CLI::Range(1, 36500));
  issue->add_option("--publish", o.publish, "Your own identity: a topic (or pattern, e.g. 'hil/*') it may publish (repeatable)");
  issue->add_option("--subscribe", o.subscribe, "Your own identity: a topic (or pattern) it may subscribe (repeatable)");
  CLI::App* revoke = cmd->add_subcommand("revoke", "Revoke an identity's certificate: add it to crl.pem");
  revoke->add_option("dir", o.dir, "Security directory")->required();
  revoke->add_option("name", o.name, "Identity")->required();
  CLI::App* check = cmd->add_subcommand("check", "Check every identity's files as a node does before it joins");
  check->add_option("dir", o.dir, std::string("Directory (default ") + kDefaultSecurityDir + ")");
}

int run_security(const CLI::App& app, const SecurityOptions& o) {
  const CLI::App* cmd = app.get_subcommand("security");
  try {
    if (cmd->got_subcommand("init")) {
      launch::init_security_dir(o.dir, o.days, std::cout);
    } else if (cmd->got_subcommand("issue")) {
      launch::issue_identity(o.dir, o.name, o.days, {o.publish, o.subscribe}, std::cout);
    } else if (cmd->got_subcommand("revoke")) {
      launch::revoke_identity(o.dir, o.name, std::cout);
    } else {
      std::cout << "hil security: " << fs::absolute(o.dir).string() << "\n";
      return launch::check_security_dir(o.dir, std::cout) ? 0 : 3;
    }
  } catch (const std::exception& e) {
    std::cerr << "hil security: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

std::vector<std::string> SecureRun::drill_args() const {
  if (!on) return {};
  return {"--secure", "--security-dir", fs::absolute(dir).string()};
}

void add_secure_options(CLI::App* cmd, SecureRun& s) {
  cmd->add_flag("--secure", s.on,
                "DDS Security: every node authenticates with its certificate, may publish only its own topics, and\n"
                "everything on DDS is encrypted (make the files once with `hil security init`; docs/security.md)");
  cmd->add_option("--security-dir", s.dir, std::string("The files of --secure (default ") + kDefaultSecurityDir + ")");
}

std::string SecureRun::absolute_dir(std::string& out) const {
  out = fs::absolute(dir).lexically_normal().string();
  if (!fs::is_directory(out)) return "--secure: " + out + " is not a directory (make it with `hil security init " + dir + "`)";
  return "";
}

std::string apply_secure_run(const SecureRun& s, config::RunConfig& rc) {
  if (!s.on) return "";
  if (const std::string why = s.absolute_dir(rc.security_dir); !why.empty()) return why;
  return launch::run_security_problem(rc);
}

}  // namespace hil::cli
