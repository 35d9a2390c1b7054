// A test process' scratch directory under $TMPDIR, removed when the process ends: for every
// test that writes files (the in-process ones too, which include this header alone).
#pragma once

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

namespace hil::test {

// The scratch directory of this test process, $TMPDIR/PREFIX-<pid>: created on first use and
// removed with everything in it when the process ends, whether its tests passed or failed
// (HIL_KEEP_TEST_DIRS=1 keeps it and prints where). A test process killed before it could
// clean up (a crash, a ctest timeout) leaves its directory to the next one with the same
// prefix, which removes the directories of processes that no longer exist (but not the ones
// HIL_KEEP_TEST_DIRS=1 kept, marked by a file KEPT: a loop over a flaky test keeps them all).
class ScratchDir {
 public:
  static constexpr const char* kKeptMarker = "KEPT";
  explicit ScratchDir(const std::string& prefix) {
    namespace fs = std::filesystem;
    const fs::path tmp = fs::temp_directory_path();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(tmp, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix + "-", 0) != 0) continue;
      const std::string pid = name.substr(prefix.size() + 1);
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (fs::exists(e.path() / kKeptMarker, ec)) continue;  // HIL_KEEP_TEST_DIRS=1 kept it for a person
      if (kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
    }
    path_ = tmp / (prefix + "-" + std::to_string(getpid()));
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    if (const char* keep = std::getenv("HIL_KEEP_TEST_DIRS"); keep != nullptr && std::string(keep) == "1") {
      std::ofstream(path_ / kKeptMarker) << "kept by HIL_KEEP_TEST_DIRS=1; remove the directory when done\n";
      std::cerr << "HIL_KEEP_TEST_DIRS=1: kept " << path_ << "\n";
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// $TMPDIR/PREFIX-<pid> (one per test process, see ScratchDir).
inline const std::filesystem::path& scratch_dir(const std::string& prefix) {
  static const ScratchDir dir(prefix);
  return dir.path();
}

// A file's whole text ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A path NAME in the scratch directory that does not exist (for --run-dir).
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = scratch_dir(prefix) / name;
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace hil::test
