// The `controller:` field of drill and campaign files: a command, or {command, version}.
#pragma once

#include <filesystem>

#include "hil/config/controller_command.hpp"
#include "yaml_fields.hpp"

namespace hil::config::detail {

// The command resolved against the file's directory (resolve_controller_command); errors
// name the file, line and field.
inline ControllerCommand read_controller(const Map& m, const std::string& key) {
  const YAML::Node n = m.get(key);
  ControllerCommand c;
  Where command_at = m.where(key);
  if (n.IsScalar()) {
    c.command = n.as<std::string>();
  } else {
    const Map sub(n, m.source(), m.field(key), {"command", "version"});
    c.command = sub.text("command");
    command_at = sub.where("command");
    if (sub.has("version")) c.version = sub.text("version");
  }
  const std::string base = std::filesystem::absolute(m.source()).parent_path().string();
  std::string at = command_at.source;
  if (command_at.mark.line >= 0) at += ":" + std::to_string(command_at.mark.line + 1);
  at += ": field '" + command_at.field + "'";
  try {
    c.command = resolve_controller_command(c.command, base, at);
  } catch (const ConfigError& e) {
    throw ConfigError(e.what() + std::string(" (docs/controller.md)"));
  }
  return c;
}

// As read_controller reads it: nothing when none is given, the command alone, or
// {command, version} when a version is set.
inline void emit_controller(YAML::Emitter& e, const char* key, const ControllerCommand& c) {
  if (!c.given()) return;
  e << YAML::Key << key << YAML::Value;
  if (c.version.empty()) {
    e << c.command;
    return;
  }
  e << YAML::Flow << YAML::BeginMap << YAML::Key << "command" << YAML::Value << c.command << YAML::Key << "version"
    << YAML::Value << c.version << YAML::EndMap;
}

}  // namespace hil::config::detail
