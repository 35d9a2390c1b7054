#include "hil/config/controller_command.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "hil/config/airframe_file.hpp"

namespace hil::config {

namespace fs = std::filesystem;

std::vector<std::string> split_command(const std::string& command, const std::string& what) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (std::size_t i = 0; i < command.size(); ++i) {
    const char c = command[i];
    if (quote != 0) {
      if (c == quote) {
        quote = 0;
      } else if (quote == '"' && c == '\\' && i + 1 < command.size() && (command[i + 1] == '"' || command[i + 1] == '\\')) {
        word += command[++i];
      } else {
        word += c;
      }
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == '\\' && i + 1 < command.size()) {
      word += command[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote != 0) throw ConfigError(what + ": '" + command + "': a " + std::string(1, quote) + " quote is not closed");
  if (in_word) words.push_back(word);
  if (words.empty()) throw ConfigError(what + ": empty command (give the controller's executable and its arguments)");
  return words;
}

namespace {

bool executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
}

// Quotes a word for the command's text when it needs it (so that split_command reads it back).
std::string shell_word(const std::string& w) {
  if (!w.empty() && w.find_first_of(" \t\n'\"\\") == std::string::npos) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string resolve_controller_command(const std::string& command, const std::string& base_dir, const std::string& what) {
  std::vector<std::string> words = split_command(command, what);
  const std::string& program = words.front();
  fs::path found;
  if (program.find('/') != std::string::npos) {
    found = fs::path(program).is_absolute() ? fs::path(program) : fs::path(base_dir) / program;
    if (!executable_file(found))
      throw ConfigError(what + ": '" + command + "': " + found.lexically_normal().string() + " is no executable file");
  } else {
    const char* path = std::getenv("PATH");
    std::string dirs = path != nullptr ? path : "";
    for (std::size_t at = 0; found.empty() && at <= dirs.size();) {
      const std::size_t end = std::min(dirs.find(':', at), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(at, end - at)) / program;
      if (end > at && executable_file(candidate)) found = candidate;
      at = end + 1;
    }
    if (found.empty()) throw ConfigError(what + ": '" + command + "': no executable '" + program + "' in $PATH");
  }
  words.front() = fs::absolute(found).lexically_normal().string();
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + shell_word(w);
  return out;
}

std::vector<std::string> expand_placeholders(std::vector<std::string> words, const std::string& run_config,
                                             const std::string& run_dir, unsigned domain) {
  const std::pair<std::string, std::string> values[] = {
      {"{run_config}", run_config}, {"{run_dir}", run_dir}, {"{domain}", std::to_string(domain)}};
  for (std::string& w : words) {
    for (const auto& [key, value] : values) {
      for (std::size_t at = w.find(key); at != std::string::npos; at = w.find(key, at + value.size())) w.replace(at, key.size(), value);
    }
  }
  return words;
}

}  // namespace hil::config
