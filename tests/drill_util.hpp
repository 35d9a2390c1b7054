// `hil drill` from a test: run it, check the exit status and the last line, read the report.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.hpp"

namespace hil::test {

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return nlohmann::json::parse(in);
}

// `hil drill ARGS --run-dir DIR`: the exit status, the run directory as the last line, and
// DIR/report.json.
// A real-time drill is flown again when the machine did not hold real time
// (run_hil_in_real_time).
inline nlohmann::json run_drill(const std::string& args, const std::filesystem::path& dir, int expect_exit = 0,
                                bool real_time = false) {
  const std::string cmd = "drill " + args + " --run-dir " + dir.string();
  const Result r = real_time ? run_hil_in_real_time(cmd, dir) : run_hil(cmd);
  EXPECT_EQ(r.exit_code, expect_exit) << r.out;
  EXPECT_NE(r.out.find(dir.string() + "\n"), std::string::npos) << r.out;
  return read_json(dir / "report.json");
}

inline bool has_event(const nlohmann::json& report, const std::string& kind) {
  for (const auto& e : report["events"]) {
    if (e["kind"] == kind) return true;
  }
  return false;
}

}  // namespace hil::test
