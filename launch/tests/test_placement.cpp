// Lockstep scheduling: which node goes where (the policy), and that spawn() really puts a
// child on its CPU, nice value and scheduling policy (read back from the child's /proc/self,
// by the kernel).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "hil/launch/process.hpp"
#include "hil/launch/session.hpp"

namespace fs = std::filesystem;
using namespace hil;

namespace {
config::RunConfig run(config::TimeMode mode, config::Wiring wiring) {
  config::RunConfig rc;
  rc.time_mode = mode;
  rc.wiring = wiring;
  return rc;
}
}  // namespace

TEST(Placement, LockstepSilPinsPlantAndControllerApartAndNicesTheRecorder) {
  unsetenv("HIL_LOCKSTEP_SCHEDULING");
  const auto rc = run(config::TimeMode::kLockstep, config::Wiring::kSil);
  const std::vector<int> cpus = {2, 5};
  EXPECT_EQ(launch::lockstep_placement(rc, "plant", cpus).cpu, 2);
  EXPECT_EQ(launch::lockstep_placement(rc, "controller", cpus).cpu, 5);
  EXPECT_EQ(launch::lockstep_placement(rc, "ground_station", cpus).cpu, -1);
  EXPECT_EQ(launch::lockstep_placement(rc, "ground_station", cpus).nice, 10);
  EXPECT_EQ(launch::lockstep_placement(rc, "plant", cpus).nice, 0);
  for (const char* n : {"plant", "controller", "ground_station", "can_bridge", "esc1"})
    EXPECT_TRUE(launch::lockstep_placement(rc, n, cpus).batch) << n;
  // One CPU: nothing to pin to; the recorder still yields to the loop.
  EXPECT_EQ(launch::lockstep_placement(rc, "plant", {0}).cpu, -1);
  EXPECT_EQ(launch::lockstep_placement(rc, "ground_station", {0}).nice, 10);
}

TEST(Placement, RealTimeHilAndOffLeaveNodesToTheScheduler) {
  unsetenv("HIL_LOCKSTEP_SCHEDULING");
  const std::vector<int> cpus = {0, 1};
  const auto realtime = run(config::TimeMode::kRealtime, config::Wiring::kSil);
  for (const char* n : {"plant", "controller", "ground_station"}) {
    EXPECT_EQ(launch::lockstep_placement(realtime, n, cpus).cpu, -1) << n;
    EXPECT_EQ(launch::lockstep_placement(realtime, n, cpus).nice, 0) << n;
    EXPECT_FALSE(launch::lockstep_placement(realtime, n, cpus).batch) << n;
  }
  const auto hil = run(config::TimeMode::kLockstep, config::Wiring::kHil);
  EXPECT_EQ(launch::lockstep_placement(hil, "plant", cpus).cpu, -1);
  EXPECT_EQ(launch::lockstep_placement(hil, "ground_station", cpus).nice, 10);
  EXPECT_TRUE(launch::lockstep_placement(hil, "can_bridge", cpus).batch);
  setenv("HIL_LOCKSTEP_SCHEDULING", "off", 1);
  const auto sil = run(config::TimeMode::kLockstep, config::Wiring::kSil);
  EXPECT_EQ(launch::lockstep_placement(sil, "plant", cpus).cpu, -1);
  EXPECT_EQ(launch::lockstep_placement(sil, "ground_station", cpus).nice, 0);
  EXPECT_FALSE(launch::lockstep_placement(sil, "controller", cpus).batch);
  setenv("HIL_LOCKSTEP_SCHEDULING", "yes", 1);
  try {
    launch::lockstep_placement(sil, "plant", cpus);
    ADD_FAILURE() << "HIL_LOCKSTEP_SCHEDULING=yes accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("HIL_LOCKSTEP_SCHEDULING='yes'"), std::string::npos) << e.what();
  }
  unsetenv("HIL_LOCKSTEP_SCHEDULING");
}

TEST(Placement, SpawnPutsTheChildOnItsCpuNiceAndPolicy) {
  const std::vector<int> cpus = launch::allowed_cpus();
  ASSERT_FALSE(cpus.empty());
  const fs::path log = fs::temp_directory_path() / ("hil-placement-" + std::to_string(getpid()) + ".log");
  launch::SpawnOptions where;
  where.cpu = cpus.back();
  where.nice = 7;
  where.batch = true;
  // awk reads its own /proc/self: fields 19 and 41 of stat are the nice value and the policy.
  launch::Child c = launch::spawn(
      "sh", "/bin/sh",
      {"-c", "grep Cpus_allowed_list /proc/self/status; awk '{print \"nice \" $19 \" policy \" $41}' /proc/self/stat"},
      log.string(), false, where);
  for (int i = 0; i < 500 && !launch::poll(c); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  launch::stop(c, std::chrono::seconds(1));  // reaps it (had it hung: kills it)
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  fs::remove(log);
  EXPECT_NE(text.str().find("Cpus_allowed_list:\t" + std::to_string(cpus.back()) + "\n"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("nice 7 policy 3\n"), std::string::npos) << text.str();  // 3: SCHED_BATCH
}
