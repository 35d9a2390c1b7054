// compare_run_logs on logs written here with known differences.
#include <gtest/gtest.h>

#include <filesystem>

#include "hil/replay/log_compare.hpp"
#include "CanFramesPubSubTypes.h"
#include "NodeStatePubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_writer.hpp"

namespace hil::replay {
namespace {

namespace fs = std::filesystem;

struct Tweak {
  std::size_t state_sample = SIZE_MAX;  // this vehicle state's p_W_m z gets +0.25
  std::size_t frame_sample = SIZE_MAX;  // this CAN batch's frame id gets +0x10
  bool shift_can_stamps = false;        // every CAN frame stamped 1 s later (wall clock)
  std::size_t states = 10;
  std::uint64_t recv_offset_ns = 0;
  std::size_t duplicate_state = SIZE_MAX;  // this vehicle state is recorded twice
};

// 10 vehicle states at 2 ms (z = 1 + 0.01 k), 5 CAN batches at 4 ms, one frame each.
void write_log(const std::string& path, const Tweak& tw) {
  logs::WriterConfig wc;
  wc.background_flush = false;
  wc.fsync_on_close = false;
  logs::RunLogWriter w(wc);
  w.open(path, "compare", logs::OpenMode::kOverwrite);
  hil::msg::VehicleStatePubSubType vs_type;
  hil::msg::CanFrameBatchPubSubType can_type;
  const auto vs = w.add_topic("hil/vehicle_state", vs_type.getName(), "");
  const auto can = w.add_topic("hil/can_frames", can_type.getName(), "");
  for (std::uint32_t k = 0; k < tw.states; ++k) {
    hil::msg::VehicleState m;
    m.sim_time_ns(2'000'000ull * k);
    m.seq(k);
    m.p_W_m({0.0, 0.0, 1.0 + 0.01 * k + (k == tw.state_sample ? 0.25 : 0.0)});
    w.write(vs, tw.recv_offset_ns + 10 * k, static_cast<std::int64_t>(m.sim_time_ns()), k, logs::serialize_sample(vs_type, m));
    if (k == tw.duplicate_state) {
      w.write(vs, tw.recv_offset_ns + 10 * k + 5, static_cast<std::int64_t>(m.sim_time_ns()), k,
              logs::serialize_sample(vs_type, m));
    }
    if (k % 2 == 0) {
      const std::uint32_t b = k / 2;
      hil::msg::CanFrameBatch batch;
      batch.sim_time_ns(m.sim_time_ns());
      batch.seq(b);
      hil::msg::CanFrame f;
      f.timestamp_us(1'765'800'000'000'000ull + 4000 * b + (tw.shift_can_stamps ? 1'000'000 : 0));
      f.id(0x100 + b + (b == tw.frame_sample ? 0x10 : 0));
      f.len(1);
      batch.frames({f});
      w.write(can, tw.recv_offset_ns + 10 * k + 1, static_cast<std::int64_t>(m.sim_time_ns()), b,
              logs::serialize_sample(can_type, batch));
    }
  }
  w.close();
}

// hil/can_frames alone: one batch of frames with these ids per entry, 2 ms apart.
void write_can_log(const std::string& path, const std::vector<std::vector<std::uint32_t>>& batches, bool extended) {
  hil::msg::CanFrameBatchPubSubType type;
  logs::WriterConfig wc;
  wc.background_flush = false;
  wc.fsync_on_close = false;
  logs::RunLogWriter w(wc);
  w.open(path, "", logs::OpenMode::kOverwrite);
  const auto id = w.add_topic("hil/can_frames", type.getName(), "");
  for (std::uint32_t b = 0; b < batches.size(); ++b) {
    hil::msg::CanFrameBatch batch;
    batch.sim_time_ns(2'000'000ull * b);
    batch.seq(b);
    std::vector<hil::msg::CanFrame> frames;
    for (std::uint32_t can_id : batches[b]) {
      hil::msg::CanFrame f;
      f.id(can_id);
      f.extended(extended);
      frames.push_back(f);
    }
    batch.frames(frames);
    w.write(id, 0, static_cast<std::int64_t>(batch.sim_time_ns()), b, logs::serialize_sample(type, batch));
  }
  w.close();
}

class LogCompare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hil_log_compare_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(LogCompare, SameSamplesAreIdenticalWhateverTheReceiveTimes) {
  write_log(path("a.hlog"), {});
  Tweak later;
  later.recv_offset_ns = 123'456'789;
  write_log(path("b.hlog"), later);
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(c.first.has_value()) << divergence_text(*c.first);
  EXPECT_EQ(c.topics, 2u);
  EXPECT_EQ(c.samples_compared, 10u);    // vehicle states
  EXPECT_EQ(c.can_frames_compared, 5u);  // one per batch
}

TEST_F(LogCompare, TheEarliestDivergenceInSimulatedTimeIsReportedWithTheField) {
  write_log(path("a.hlog"), {});
  Tweak tw;
  tw.state_sample = 7;  // t = 14 ms
  tw.frame_sample = 2;  // t = 8 ms: earlier, though in a topic compared later
  write_log(path("b.hlog"), tw);
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  ASSERT_TRUE(c.first.has_value());
  EXPECT_EQ(c.first->topic, "hil/can_frames");
  EXPECT_EQ(c.first->sim_time_ns, 8'000'000);
  EXPECT_EQ(c.first->seq, 2u);
  // The bus lost frame 0x102 (258) and carried 0x112 instead: the recorded one is named.
  EXPECT_EQ(c.first->field, "frame0");
  EXPECT_EQ(c.first->old_value, "id=258 len=1 data=00 tx=0 extended=0");
  EXPECT_EQ(c.first->new_value, "(not on the bus)");
  EXPECT_EQ(divergence_text(*c.first),
            "hil/can_frames at t = 0.008000 s (seq 2, sample 2): frame0 id=258 len=1 data=00 tx=0 extended=0 (recorded) vs "
            "(not on the bus) (re-run)");

  Tweak only_state;
  only_state.state_sample = 7;
  write_log(path("c.hlog"), only_state);
  const LogComparison s = compare_run_logs(path("a.hlog"), path("c.hlog"));
  ASSERT_TRUE(s.first.has_value());
  EXPECT_EQ(s.first->topic, "hil/vehicle_state");
  EXPECT_EQ(s.first->sim_time_ns, 14'000'000);
  EXPECT_EQ(s.first->field, "p_W_m_z");
  EXPECT_EQ(s.first->old_value, "1.07");
  EXPECT_EQ(s.first->new_value, "1.32");
}

TEST_F(LogCompare, CanFrameKernelStampsAreWallClockAndExcluded) {
  write_log(path("a.hlog"), {});
  Tweak tw;
  tw.shift_can_stamps = true;
  write_log(path("b.hlog"), tw);
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(c.first.has_value()) << divergence_text(*c.first);
  EXPECT_EQ(c.can_frames_compared, 5u);
}

// Which batch a frame lands in and the order within a tick follow the scheduling.
TEST_F(LogCompare, CanFramesAreTheMultisetTheBusCarried) {
  const auto write = [](const std::string& path, const std::vector<std::vector<std::uint32_t>>& batches) {
    write_can_log(path, batches, false);
  };
  write(path("a.hlog"), {{1, 2, 3}, {4, 5}, {6}});
  write(path("b.hlog"), {{3, 1}, {2, 5, 4}, {6}});
  const LogComparison same = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(same.first.has_value()) << divergence_text(*same.first);
  EXPECT_EQ(same.can_frames_compared, 6u);

  write(path("c.hlog"), {{3, 1}, {2, 5, 4}, {6, 7}});  // one frame more
  const LogComparison more = compare_run_logs(path("a.hlog"), path("c.hlog"));
  ASSERT_TRUE(more.first.has_value());
  EXPECT_EQ(more.first->sim_time_ns, 4'000'000);
  EXPECT_EQ(more.first->field, "frame1");
  EXPECT_EQ(more.first->old_value, "(not on the bus)");
  EXPECT_EQ(more.first->new_value, "id=7 len=0 data= tx=0 extended=0");
}

// The bridge's discovery before the first GlobalTimeSync follows wall-clock retries: its
// frames are counted, not compared; what follows the sync is.
TEST_F(LogCompare, TheBridgesDiscoveryBeforeTheFirstTimeSyncIsCountedNotCompared) {
  const auto write = [](const std::string& path, const std::vector<std::uint32_t>& ids) { write_can_log(path, {ids}, true); };
  // DroneCAN ids: GetNodeInfo response of node 22 to node 10 (service 1), NodeStatus (341)
  // of node 20, GlobalTimeSync (4) of node 10 at priority 8, RPMCommand (1031) of node 10.
  const std::uint32_t info = 0x1E010A96, status = 0x18015514, sync = 0x0800040A, command = 0x1004070A;
  write(path("a.hlog"), {info, info, info, status, sync, command});
  write(path("b.hlog"), {info, status, info, sync, command});
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(c.first.has_value()) << divergence_text(*c.first);
  EXPECT_EQ(c.discovery_frames, 4u + 3u);
  EXPECT_EQ(c.can_frames_compared, 2u);
  write(path("c.hlog"), {info, sync, command, command});  // after the sync, a frame more
  const LogComparison more = compare_run_logs(path("a.hlog"), path("c.hlog"));
  ASSERT_TRUE(more.first.has_value());
  EXPECT_EQ(more.first->field, "frame3");
}

TEST_F(LogCompare, AShorterRunDivergesAtItsFirstMissingSample) {
  write_log(path("a.hlog"), {});
  Tweak tw;
  tw.states = 6;  // vehicle states 0..5, CAN batches 0..2
  write_log(path("b.hlog"), tw);
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  ASSERT_TRUE(c.first.has_value());
  // State 6 and batch 3 are both missing at 12 ms: a tie goes to the topic whose first sample came first.
  EXPECT_EQ(c.first->topic, "hil/vehicle_state");
  EXPECT_EQ(c.first->sim_time_ns, 12'000'000);
  EXPECT_EQ(c.first->seq, 6u);
  EXPECT_EQ(c.first->field, "samples");
  EXPECT_EQ(c.first->old_value, "10 samples");
  EXPECT_EQ(c.first->new_value, "6 samples");
}

TEST_F(LogCompare, ASampleRecordedTwiceInARowIsSkippedAndCounted) {
  Tweak twice;
  twice.duplicate_state = 4;
  write_log(path("a.hlog"), twice);
  write_log(path("b.hlog"), {});
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(c.first.has_value()) << divergence_text(*c.first);
  EXPECT_EQ(c.old_duplicates, 1u);
  EXPECT_EQ(c.new_duplicates, 0u);
}

// Lifecycle states depend on discovery timing: left out, counted.
TEST_F(LogCompare, NodeStatesAreNotComparedButCounted) {
  hil::msg::NodeStatePubSubType type;
  const auto write = [&](const std::string& path, const std::vector<std::string>& order, const std::string& plant_detail) {
    logs::WriterConfig wc;
    wc.background_flush = false;
    wc.fsync_on_close = false;
    logs::RunLogWriter w(wc);
    w.open(path, "", logs::OpenMode::kOverwrite);
    const auto id = w.add_topic("hil/node_state", type.getName(), "");
    for (const std::string& node : order) {
      hil::msg::NodeState m;
      m.node(node);
      m.state(hil::msg::NODE_RUNNING);
      m.detail(node == "plant" ? plant_detail : "");
      w.write(id, 0, 0, 0, logs::serialize_sample(type, m));
    }
    w.close();
  };
  write(path("a.hlog"), {"controller", "plant"}, "");
  write(path("b.hlog"), {"plant", "controller", "plant"}, "late");
  const LogComparison c = compare_run_logs(path("a.hlog"), path("b.hlog"));
  EXPECT_FALSE(c.first.has_value()) << divergence_text(*c.first);
  EXPECT_EQ(c.topics, 0u);
  EXPECT_EQ(c.excluded_topics, std::vector<std::string>{"hil/node_state"});
  EXPECT_EQ(c.excluded_samples, 5u);
}

}  // namespace
}  // namespace hil::replay
