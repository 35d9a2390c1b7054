// `hil reproduce` end to end on its fast rows: the run directory, reproduce.json with the
// documented fields (docs/reproduce.md), reproduce.html, --only and its error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test_util.hpp"

namespace {

std::string last_line(const std::string& s) {
  const std::string t = s.substr(0, s.find_last_not_of('\n') + 1);
  return t.substr(t.find_last_of('\n') + 1);
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(CliReproduce, FastRowsWriteJsonAndHtmlIntoTheRunDirectory) {
  const std::filesystem::path dir = hil::test::scratch_dir("hil-reproduce") / "fast";
  const hil::test::Result r = hil::test::run_hil("reproduce --fast --run-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(last_line(r.out), dir.string());
  const nlohmann::json j = nlohmann::json::parse(read(dir / "reproduce.json"));
  ASSERT_EQ(j["rows"].size(), 10u);
  for (const auto& row : j["rows"])
    for (const char* key : {"id", "seed", "source", "paper_value", "our_value", "command", "tolerance", "verdict", "reason", "data"})
      EXPECT_TRUE(row.contains(key)) << key << " in " << row.dump();
  // Seed 003's 1.6933 kJ is the one fast row that differs, with its reason (docs/reproduce.md).
  EXPECT_EQ(j["differ"], 1);
  EXPECT_EQ(j["rows"][9]["id"], "003-energy");
  EXPECT_EQ(j["rows"][9]["verdict"], "differs");
  const std::string html = read(dir / "reproduce.html");
  EXPECT_NE(html.find("003-energy"), std::string::npos);
  EXPECT_NE(r.out.find("[10/10] 003-energy"), std::string::npos) << r.out;  // a progress line per row
}

TEST(CliReproduce, OnlyRunsOneRowAndNamesTheRowsOfAnUnknownId) {
  const std::filesystem::path dir = hil::test::scratch_dir("hil-reproduce") / "one";
  const hil::test::Result one = hil::test::run_hil("reproduce --only 000-prop5 --run-dir " + dir.string());
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const nlohmann::json j = nlohmann::json::parse(read(dir / "reproduce.json"));
  ASSERT_EQ(j["rows"].size(), 1u);
  EXPECT_EQ(j["rows"][0]["verdict"], "agrees");  // Prop. 5: the star hexarotor is fully vulnerable
  const hil::test::Result bad = hil::test::run_hil("reproduce --only nope");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--only nope: no such row"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("000-yhex-search"), std::string::npos) << bad.out;
}
