// What the config tests share: their files, written into a scratch directory of the test
// process (removed with it), and the message of the ConfigError a call throws.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "hil/config/airframe_file.hpp"

struct Scratch {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hil-config-test-" + std::to_string(getpid()));
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

// The message of the ConfigError `f` throws ("" when it throws none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const hil::config::ConfigError& e) {
    return e.what();
  }
  return "";
}
