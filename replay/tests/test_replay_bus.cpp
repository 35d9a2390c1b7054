// `hil replay RUN --can` end to end in the vcan sandbox: the frames candump captures while
// the replay runs are the recorded ones (id + data, in order) as `hil log export --candump`
// gives them, and that export played with canplayer gives the same frames too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "../../tests/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

// A shell command's exit status and output (stdout and stderr).
hil::test::Result sh(const std::string& cmd) {
  hil::test::Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t got = 0;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, got);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// "ID#DATA" of each line of a candump -L log ("(stamp) iface ID#DATA"), in order.
std::vector<std::string> frames_of(const fs::path& candump_log) {
  std::vector<std::string> out;
  std::ifstream in(candump_log);
  for (std::string line; std::getline(in, line);) {
    const auto space = line.rfind(' ');
    if (space != std::string::npos) out.push_back(line.substr(space + 1));
  }
  return out;
}

}  // namespace

TEST(ReplayBus, CandumpSeesTheRecordedFramesInOrder) {
  const fs::path dir = hil::test::fresh_dir("hil-replay-bus", "work");
  const fs::path run = dir / "run";
  fs::create_directories(dir);
  // One sandbox at a time on this machine (the lock), for the recording and for the capture.
  const std::string lock = "flock /tmp/hil-sandbox.lock ";
  const auto fly = sh(lock + HIL_BINARY + " fly tilt-hex --manoeuvre hover --duration 1 --hil --quiet --run-dir " + run.string());
  ASSERT_EQ(fly.exit_code, 0) << fly.out;
  const auto exp = sh(std::string(HIL_BINARY) + " log export " + (run / "run.hlog").string() +
                      " --topic hil/can_frames --candump --out " + (dir / "export.log").string());
  ASSERT_EQ(exp.exit_code, 0) << exp.out;
  const std::vector<std::string> recorded = frames_of(dir / "export.log");
  ASSERT_GT(recorded.size(), 1000u);  // 1 s: six ESCs' Status at 100 Hz and the commands

  // candump starts listening before each sender; the sleeps let it settle (one slow CPU).
  std::ofstream script(dir / "capture.sh");
  script << "#!/bin/sh\ncd '" << dir.string() << "'\n"
         << "candump -L vcan0 > replay.candump & dump=$!\nsleep 1\n"
         << HIL_BINARY << " replay run --can --quiet > replay.out 2>&1; echo $? > replay.status\n"
         << "sleep 1; kill $dump; wait $dump\n"
         << "candump -L vcan0 > canplayer.candump & dump=$!\nsleep 1\n"
         << "canplayer -I export.log > canplayer.out 2>&1; echo $? > canplayer.status\n"
         << "sleep 1; kill $dump; wait $dump\nexit 0\n";
  script.close();
  fs::permissions(dir / "capture.sh", fs::perms::owner_all);
  const auto cap = sh(lock + HIL_SOURCE_DIR + "/sandbox/run-in-vcan-sandbox --timeout 600 -- " + (dir / "capture.sh").string());
  ASSERT_EQ(cap.exit_code, 0) << cap.out;

  const std::string replay_out = hil::test::read_text(dir / "replay.out");
  EXPECT_EQ(hil::test::read_text(dir / "replay.status"), "0\n") << replay_out;
  EXPECT_NE(replay_out.find(": " + std::to_string(recorded.size()) + " frames sent, 0 failed"), std::string::npos) << replay_out;
  const std::vector<std::string> replayed = frames_of(dir / "replay.candump");
  ASSERT_EQ(replayed.size(), recorded.size()) << replay_out;
  for (size_t i = 0; i < recorded.size(); ++i) ASSERT_EQ(replayed[i], recorded[i]) << "frame " << i;
  // At the recorded pace: never faster than the recorded span (s).
  const auto span = replay_out.find("recorded span ");
  const auto sent = replay_out.find("sent in ");
  ASSERT_NE(span, std::string::npos) << replay_out;
  ASSERT_NE(sent, std::string::npos) << replay_out;
  EXPECT_GE(std::stod(replay_out.substr(sent + 8)), 0.95 * std::stod(replay_out.substr(span + 14))) << replay_out;

  EXPECT_EQ(hil::test::read_text(dir / "canplayer.status"), "0\n") << hil::test::read_text(dir / "canplayer.out");
  EXPECT_EQ(frames_of(dir / "canplayer.candump"), recorded);
}

// A SIL run has no bus: refused before any sandbox boot, saying why.
TEST(ReplayBus, SilRunHasNoBusToReplay) {
  const fs::path run = hil::test::fresh_dir("hil-replay-bus", "sil");
  const auto fly =
      sh(std::string(HIL_BINARY) + " fly tilt-hex --manoeuvre hover --duration 0.2 --quiet --run-dir " + run.string());
  ASSERT_EQ(fly.exit_code, 0) << fly.out;
  const auto r = sh(std::string(HIL_BINARY) + " replay " + run.string() + " --can");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("has no topic hil/can_frames"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("sandbox"), std::string::npos) << "no sandbox for bad input: " << r.out;
}
