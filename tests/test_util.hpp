// Running the real `hil` binary from a test, as a user would; the test's scratch directory.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>

namespace hil::test {

// The scratch directory of this test process, $TMPDIR/PREFIX-<pid>: created on first use and
// removed with everything in it when the process ends, whether its tests passed or failed
// (HIL_KEEP_TEST_DIRS=1 keeps it and prints where). A test process killed before it could
// clean up (a crash, a ctest timeout) leaves its directory to the next one with the same
// prefix, which removes the directories of processes that no longer exist.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix) {
    namespace fs = std::filesystem;
    const fs::path tmp = fs::temp_directory_path();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(tmp, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix + "-", 0) != 0) continue;
      const std::string pid = name.substr(prefix.size() + 1);
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
    }
    path_ = tmp / (prefix + "-" + std::to_string(getpid()));
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    if (const char* keep = std::getenv("HIL_KEEP_TEST_DIRS"); keep != nullptr && std::string(keep) == "1") {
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

// A path NAME in the scratch directory that does not exist (for --run-dir).
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = scratch_dir(prefix) / name;
  std::filesystem::remove_all(d);
  return d;
}

struct Result {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// `hil ARGS` (in `cwd` when given), waiting for it to end.
inline Result run_hil(const std::string& args, const std::string& cwd = "") {
  const std::string cmd = (cwd.empty() ? "" : "cd '" + cwd + "' && ") + std::string(HIL_BINARY) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t got = 0;
  while ((got = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), got);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A real-time run (`hil fly/drill ... --realtime --run-dir DIR`) whose test is about
// something else than the machine's pace (a drill's kill and restart, the jitter figures).
// On a shared machine (CI) a stall outside the run can cost it real time; the run then says
// "real time not held" with exit 3, which is the product telling the truth (test_realtime
// checks that). Such a run is flown again, in a fresh DIR, up to `attempts` times, and each
// repeat is printed; any other outcome is returned as it is.
inline Result run_hil_in_real_time(const std::string& args, const std::filesystem::path& dir, int attempts = 3) {
  Result r;
  for (int attempt = 1; attempt <= attempts; ++attempt) {
    std::filesystem::remove_all(dir);
    r = run_hil(args);
    const bool machine_fell_behind = r.exit_code == 3 && r.out.find("real time not held") != std::string::npos;
    if (!machine_fell_behind || attempt == attempts) break;
    const std::size_t at = r.out.rfind("real time not held");
    std::cout << "attempt " << attempt << " of " << attempts << ": " << r.out.substr(at, r.out.find('\n', at) - at)
              << "; flying again\n";
  }
  return r;
}

// The last lines of every node log (*.log) of a run directory: what a failed test prints, so
// that a failure seen only on CI says which node stopped and why.
inline std::string node_logs(const std::filesystem::path& run_dir, std::size_t lines = 12) {
  std::set<std::filesystem::path> logs;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(run_dir, ec)) {
    if (e.path().extension() == ".log") logs.insert(e.path());
  }
  std::string out;
  for (const auto& p : logs) {
    std::deque<std::string> tail;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) {
      tail.push_back(line);
      if (tail.size() > lines) tail.pop_front();
    }
    out += "--- " + p.filename().string() + "\n";
    for (const auto& l : tail) out += l + "\n";
  }
  return out;
}

}  // namespace hil::test
