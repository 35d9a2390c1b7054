// `hil replay --rerun` of a HIL drill: the re-run goes into the vcan sandbox as `hil drill
// --hil` does (when this kernel has no SocketCAN) and comes out identical: every simulation
// topic byte for byte, the CAN frames as the multiset the bus carried (docs/replay.md).
// Slow: two sandbox sessions, about 2 to 3 min each.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_util.hpp"

namespace fs = std::filesystem;

TEST(RerunHil, AHilDrillReRunsIdenticallyInTheSandbox) {
  const fs::path drill = hil::test::scratch_dir("hil-replay-hil") / "hil-short.yaml";
  std::ofstream(drill) << "name: hil-short\n"
                          "airframe: tilt-hex\n"
                          "wiring: hil\n"
                          "time_mode: lockstep\n"
                          "duration_s: 4\n"
                          "seed: 2\n"
                          "start_W_m: [0, 0, 1]\n"
                          "faults:\n"
                          "  - {at_s: 2, kind: rotor_fail, rotors: [1]}\n";
  const fs::path run = hil::test::fresh_dir("hil-replay-hil", "drill");
  const auto d = hil::test::run_hil("drill " + drill.string() + " --quiet --run-dir " + run.string());
  ASSERT_EQ(d.exit_code, 0) << d.out << hil::test::node_logs(run);
  const fs::path again = hil::test::fresh_dir("hil-replay-hil", "again");
  const auto r = hil::test::run_hil("replay " + run.string() + " --rerun --quiet --run-dir " + again.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << hil::test::node_logs(again);
  std::istringstream lines(r.out);
  bool identical = false;
  for (std::string l; std::getline(lines, l);) identical = identical || l == "identical";
  EXPECT_TRUE(identical) << r.out;
  EXPECT_NE(r.out.find("CAN frames (as a multiset)"), std::string::npos) << r.out;
}
