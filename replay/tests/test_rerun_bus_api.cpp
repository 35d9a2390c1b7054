// The re-run's and the bus replay's library steps (rerun.hpp, bus_replay.hpp) on logs written
// here, in process: what a program other than the CLI gets back from them.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "CanFramesPubSubTypes.h"
#include "../../tests/scratch_dir.hpp"
#include "hil/config/run_config.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/replay/bus_replay.hpp"
#include "hil/replay/rerun.hpp"

namespace hil::replay {
namespace {

namespace fs = std::filesystem;

class ReplayApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hil_replay_api_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "run");
  }
  void TearDown() override { fs::remove_all(dir_); }

  logs::RunLogWriter& open_log() {
    logs::WriterConfig wc;
    wc.background_flush = false;
    wc.fsync_on_close = false;
    writer_ = std::make_unique<logs::RunLogWriter>(wc);
    writer_->open(log_path(), "test", logs::OpenMode::kOverwrite);
    return *writer_;
  }
  // A run log carrying a run configuration (seed 3, the default drill's rotor-1 fault at 5 s,
  // `time_mode`), the tilt-hex airframe and the default drill.
  void write_run_log(config::TimeMode time_mode = config::TimeMode::kLockstep) {
    config::RunConfig rc;
    rc.airframe_path = "/somewhere/tilt-hex.yaml";
    rc.seed = 3;
    rc.time_mode = time_mode;
    rc.drill = "tilt-hex-rotor1";
    config::Fault f;
    f.t_s = 5;
    f.kind = config::FaultKind::kRotorFail;
    f.rotors = {1};
    rc.faults.push_back(f);
    config::save_run_config(rc, (dir_ / "config.yaml").string());
    logs::RunLogWriter& w = open_log();
    w.attach("config.yaml", hil::test::read_text(dir_ / "config.yaml"));
    w.attach("airframe.yaml", hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "airframes/tilt-hex.yaml"));
    w.attach("drill.yaml", hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "drills/tilt-hex-rotor1.yaml"));
    w.close();
  }
  std::string run_dir() const { return (dir_ / "run").string(); }
  std::string log_path() const { return (dir_ / "run" / "run.hlog").string(); }

  fs::path dir_;
  std::unique_ptr<logs::RunLogWriter> writer_;
};

TEST_F(ReplayApiTest, RerunLoadsTheAttachedConfigurationWithTheChanges) {
  write_run_log();
  Rerun r;
  std::string error;
  ASSERT_TRUE(load_rerun(run_dir(), {"config.seed=7"}, r, error)) << error;
  EXPECT_EQ(r.source.log_path, log_path());
  EXPECT_EQ(r.config.seed, 7u);
  EXPECT_EQ(r.config.drill, "tilt-hex-rotor1");
  ASSERT_EQ(r.config.faults.size(), 1u);
  EXPECT_EQ(r.config.faults[0].t_s, 5.0);
  EXPECT_EQ(rerun_dir_stem(run_dir(), r.source.log_path), "rerun-run");
  EXPECT_EQ(rerun_dir_stem((dir_ / "flight.hlog").string(), (dir_ / "flight.hlog").string()), "rerun-flight");
}

TEST_F(ReplayApiTest, RerunRefusesDrillKeysAndRealTimeRunsSayingWhy) {
  write_run_log(config::TimeMode::kRealtime);
  Rerun r;
  std::string error;
  EXPECT_FALSE(load_rerun(run_dir(), {"drill.seed=2"}, r, error));
  EXPECT_NE(error.find("--set drill.seed=2: a re-run flies the run configuration made from the drill"), std::string::npos)
      << error;
  error.clear();
  EXPECT_FALSE(load_rerun(run_dir(), {}, r, error));
  EXPECT_NE(error.find(log_path() + ": a real-time run cannot be re-run bit for bit"), std::string::npos) << error;
  Rerun lockstep;
  error.clear();
  EXPECT_TRUE(load_rerun(run_dir(), {"config.time_mode=lockstep"}, lockstep, error)) << error;
}

TEST_F(ReplayApiTest, RerunDirectoryGetsTheRecordedDocuments) {
  write_run_log();
  Rerun r;
  std::string error;
  ASSERT_TRUE(load_rerun(run_dir(), {}, r, error)) << error;
  r.config.run_dir = (dir_ / "new").string();
  fs::create_directories(r.config.run_dir);
  ASSERT_TRUE(prepare_rerun_dir(r, "", error)) << error;
  const fs::path out = r.config.run_dir;
  EXPECT_EQ(hil::test::read_text(out / "airframe.yaml"), hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "airframes/tilt-hex.yaml"));
  EXPECT_EQ(hil::test::read_text(out / "drill.yaml"), hil::test::read_text(fs::path(HIL_SOURCE_DIR) / "drills/tilt-hex-rotor1.yaml"));
  EXPECT_EQ(r.airframe.airframe.name, "tilt-hex");
  const config::RunConfig saved = config::load_run_config((out / "config.yaml").string());
  EXPECT_EQ(saved.seed, 3u);
  EXPECT_EQ(fs::path(saved.airframe_path).lexically_normal(), (out / "airframe.yaml").lexically_normal());
}

msg::CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint64_t timestamp_us) {
  msg::CanFrame f;
  f.id(id);
  f.extended(true);
  f.len(len);
  for (std::uint8_t i = 0; i < len; ++i) f.data()[i] = static_cast<std::uint8_t>(id + i);
  f.timestamp_us(timestamp_us);
  return f;
}

TEST_F(ReplayApiTest, BusRecordingHoldsTheFramesOfTheWindowInBusOrder) {
  logs::RunLogWriter& w = open_log();
  msg::CanFrameBatchPubSubType type;
  const auto topic = w.add_topic("hil/can_frames", type.getName(), "");
  // Three batches at 0.5, 1.0 and 1.5 s of two frames each; the bridge lost 4 frames by the last.
  for (std::uint32_t k = 0; k < 3; ++k) {
    msg::CanFrameBatch b;
    b.seq(k);
    b.frames({frame(0x100 + 2 * k, 8, 1000 * k), frame(0x101 + 2 * k, 3, 1000 * k + 10)});
    b.frames_not_recorded(2 * k);
    const std::int64_t t_ns = 500'000'000LL * (k + 1);
    w.write(topic, t_ns, t_ns, k, logs::serialize_sample(type, b));
  }
  w.close();
  BusRecording rec;
  std::string error;
  ASSERT_TRUE(load_bus_recording(run_dir(), 0.75, -1.0, rec, error)) << error;
  EXPECT_EQ(rec.path, log_path());
  EXPECT_EQ(rec.batches, 3u);
  EXPECT_EQ(rec.outside_window, 2u);  // the batch at 0.5 s
  EXPECT_EQ(rec.frames_not_recorded, 4u);
  ASSERT_EQ(rec.frames.size(), 4u);
  const std::uint32_t ids[] = {0x102, 0x103, 0x104, 0x105};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rec.frames[i].id, ids[i]);
    EXPECT_TRUE(rec.frames[i].extended);
    EXPECT_EQ(rec.frames[i].len, i % 2 == 0 ? 8 : 3);
    EXPECT_EQ(rec.frames[i].data[rec.frames[i].len - 1], static_cast<std::uint8_t>(ids[i] + rec.frames[i].len - 1));
  }
  EXPECT_EQ(rec.frames[0].timestamp_us, 1000u);
  EXPECT_EQ(rec.frames[3].timestamp_us, 2010u);

  BusRecording window;
  ASSERT_TRUE(load_bus_recording(log_path(), 0.0, 1.2, window, error)) << error;
  EXPECT_EQ(window.frames.size(), 4u);  // 0.5 and 1.0 s
  EXPECT_EQ(window.outside_window, 2u);
}

TEST_F(ReplayApiTest, BusRecordingOfALogWithoutCanFramesNamesTheLogAndWhy) {
  write_run_log();
  BusRecording rec;
  std::string error;
  EXPECT_FALSE(load_bus_recording(run_dir(), 0.0, -1.0, rec, error));
  EXPECT_EQ(error, log_path() + " has no topic hil/can_frames (the CAN bridge records it in a HIL run: hil fly --hil)");
}

}  // namespace
}  // namespace hil::replay
