// hil runs: which directories are runs, what each is, and what a prune removes; checked on a
// tree made here (files as `hil fly`, `hil drill` and `hil campaign` write them), by what
// is left on disk afterwards.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "hil/postrun/run_dirs.hpp"

namespace hil::postrun {
namespace {

namespace fs = std::filesystem;

struct Tree {
  fs::path root;
  Tree() {
    char tmpl[] = "/tmp/hil_run_dirs_XXXXXX";
    root = ::mkdtemp(tmpl);
  }
  ~Tree() { fs::remove_all(root); }
  fs::path put(const std::string& rel, const std::string& text, int age_days = 0) {
    const fs::path p = root / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(24 * age_days));
    return p;
  }
};

std::int64_t now_s() {
  return std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A drill 3 days old, a flight 1 day old, a campaign 10 days old, a running drill, and
// things that are not runs: a folder of notes, someone's YAML, a link to a run, a file.
void make_runs(Tree& t) {
  t.put("20261220-100000-drill-tilt-hex-rotor1/config.yaml", "airframe: /x/airframes/tilt-hex.yaml\ndrill: d\n", 3);
  t.put("20261220-100000-drill-tilt-hex-rotor1/report.json", R"({"verdict": "recovered"})");
  t.put("20261220-100000-drill-tilt-hex-rotor1/run.hlog", std::string(5000, 'x'));
  t.put("my-flight/config.yaml", "airframe: quad.yaml\nmanoeuvre: hover\n", 1);
  t.put("my-flight/summary.json", "{}");
  t.put("20261213-090000-campaign-hexes/campaign.yaml", "name: hexes\n", 10);
  t.put("20261213-090000-campaign-hexes/campaign.json", R"({"disagreements": 2})");
  t.put("20261213-090000-campaign-hexes/d1/run.hlog", std::string(3000, 'y'));
  t.put("20261223-120000-drill-live/config.yaml", "airframe: tilt-hex.yaml\n", 30);
  t.put("20261223-120000-drill-live/run.hlog", "z");
  t.put("notes/config.yaml", "title: my notes\n", 100);
  t.put("notes/todo.txt", "keep me", 100);
  t.put("broken/config.yaml", ": : not yaml [", 100);
  t.put("readme.txt", "not a directory", 100);
  fs::create_directory_symlink(t.root / "my-flight", t.root / "link-to-flight");
}

TEST(RunDirs, FindsRunsAndOnlyRuns) {
  Tree t;
  make_runs(t);
  const int fd = ::open((t.root / "20261223-120000-drill-live/run.hlog").c_str(), O_RDWR);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as the ground station holds it
  const RunScan s = scan_runs(t.root.string());
  ASSERT_EQ(s.runs.size(), 4u);
  EXPECT_EQ(s.runs[0].name, "my-flight");  // newest first
  EXPECT_EQ(s.runs[0].kind, "fly");
  EXPECT_EQ(s.runs[0].airframe, "quad");
  EXPECT_EQ(s.runs[0].verdict, "flown");
  EXPECT_EQ(s.runs[1].kind, "drill");
  EXPECT_EQ(s.runs[1].airframe, "tilt-hex");
  EXPECT_EQ(s.runs[1].verdict, "recovered");
  EXPECT_EQ(s.runs[1].bytes, 5000u + 24u + std::string("airframe: /x/airframes/tilt-hex.yaml\ndrill: d\n").size());
  EXPECT_EQ(s.runs[2].kind, "campaign");
  EXPECT_EQ(s.runs[2].verdict, "2 disagree");
  EXPECT_TRUE(s.runs[3].running);
  EXPECT_FALSE(s.runs[1].running);
  EXPECT_EQ(s.not_runs, (std::vector<std::string>{"broken", "link-to-flight", "notes", "readme.txt"}));
  ::close(fd);
}

TEST(RunDirs, PruneKeepsTheNewestAndTheYoungAndNeverARunningRun) {
  Tree t;
  make_runs(t);
  const int fd = ::open((t.root / "20261223-120000-drill-live/run.hlog").c_str(), O_RDWR);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const RunScan s = scan_runs(t.root.string());
  auto names = [](const std::vector<const RunDir*>& v) {
    std::vector<std::string> n;
    for (const RunDir* r : v) n.push_back(r->name);
    return n;
  };
  EXPECT_TRUE(select_prune(s, {}, now_s()).empty());
  EXPECT_EQ(names(select_prune(s, {1, std::nullopt}, now_s())),
            (std::vector<std::string>{"20261220-100000-drill-tilt-hex-rotor1", "20261213-090000-campaign-hexes"}));
  EXPECT_EQ(names(select_prune(s, {std::nullopt, 5.0}, now_s())), (std::vector<std::string>{"20261213-090000-campaign-hexes"}));
  EXPECT_EQ(names(select_prune(s, {0, 2.0}, now_s())),
            (std::vector<std::string>{"20261220-100000-drill-tilt-hex-rotor1", "20261213-090000-campaign-hexes"}));
  for (const RunDir* r : select_prune(s, {0, std::nullopt}, now_s())) EXPECT_EQ(remove_run(*r), "");
  EXPECT_EQ(remove_run(s.runs[3]).find("is being recorded"), s.runs[3].path.size() + 1);
  ::close(fd);
  // What is left: the running drill, and everything that is not a run, untouched.
  EXPECT_TRUE(fs::exists(t.root / "20261223-120000-drill-live/run.hlog"));
  EXPECT_FALSE(fs::exists(t.root / "my-flight"));
  EXPECT_FALSE(fs::exists(t.root / "20261213-090000-campaign-hexes"));
  EXPECT_TRUE(fs::exists(t.root / "notes/todo.txt"));
  EXPECT_TRUE(fs::exists(t.root / "broken/config.yaml"));
  EXPECT_TRUE(fs::exists(t.root / "readme.txt"));
  EXPECT_TRUE(fs::is_symlink(t.root / "link-to-flight"));
}

// `hil reproduce` writes reproduce.json at the end; its flights are subdirectories.
TEST(RunDirs, AReproduceDirectoryIsOneRun) {
  Tree t;
  t.put("20261224-003846-reproduce/reproduce.json", R"({"rows": [], "agree": 11, "differ": 3})", 2);
  t.put("20261224-003846-reproduce/y-hex-rotor1/config.yaml", "airframe: /a/y-hex.yaml\ndrill: y-hex-rotor1\n", 2);
  const RunScan s = scan_runs(t.root.string());
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(s.runs[0].kind, "reproduce");
  EXPECT_EQ(s.runs[0].verdict, "3 differ");
  ASSERT_EQ(select_prune(s, {0, std::nullopt}, now_s()).size(), 1u);
  EXPECT_EQ(remove_run(s.runs[0]), "");
  EXPECT_FALSE(fs::exists(t.root / "20261224-003846-reproduce"));
}

TEST(RunDirs, AMissingRootIsNamed) {
  try {
    scan_runs("/nonexistent/runs");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/runs'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hil::postrun
