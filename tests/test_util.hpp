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

#include "scratch_dir.hpp"

namespace hil::test {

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

// A topic's records as `hil log export --raw` writes them, without the receive time (source
// time, seq and payload, one line each): what lockstep promises to repeat bit for bit. On a
// failed export, its output (which no run's records can equal).
inline std::string lockstep_records(const std::filesystem::path& run_dir, const std::string& topic) {
  const std::filesystem::path out = run_dir / (std::filesystem::path(topic).filename().string() + ".csv");
  const Result x = run_hil("log export " + (run_dir / "run.hlog").string() + " --topic " + topic + " --raw --out " + out.string());
  if (x.exit_code != 0) return "export failed: " + x.out;
  std::ifstream in(out);
  std::string line, rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) rows += line.substr(line.find(',') + 1) + "\n";
  return rows;
}

}  // namespace hil::test
