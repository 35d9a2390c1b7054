// The view's frames and events from a run log written here with the real writer: one frame
// per 20 ms of simulated time, each with the newest samples before it, the position error
// against the run's reference (computed here from the trajectory the test wrote), a live log
// followed as it grows, and the end of the run from summary.json / report.json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "CanFramesPubSubTypes.h"
#include "ControllerStatusPubSubTypes.h"
#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/config/run_config.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/view/run_feed.hpp"
#include "scratch_dir.hpp"

namespace hil::view {
namespace {

namespace fs = std::filesystem;

test::ScratchDir& scratch() {
  static test::ScratchDir dir("hil-test-view");
  return dir;
}

// The test's trajectory: x = 0.1 t, z = 1 + 0.05 t; the reference is (0, 0, 1).
Eigen::Vector3d p_at(double t) { return {0.1 * t, 0.0, 1.0 + 0.05 * t}; }

// A run directory with config.yaml (a drill of `duration_s` on the shipped Tilt-Hex).
std::string make_run(const std::string& name, double duration_s, config::Wiring wiring = config::Wiring::kSil) {
  const fs::path dir = scratch().path() / name;
  fs::create_directories(dir);
  config::RunConfig rc;
  rc.airframe_path = std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml";
  rc.drill = "test-drill";
  rc.duration_s = duration_s;
  rc.wiring = wiring;
  rc.p_ref_W_m = {0.0, 0.0, 1.0};
  config::Fault f;
  f.t_s = 0.5;
  f.rotors = {0};
  rc.faults = {f};
  config::save_run_config(rc, (dir / "config.yaml").string());
  return dir.string();
}

// Writes the plant's state every 2 ms and the controller's command (nominal before 0.5 s,
// failsafe with rotor 1 off after) and status, for sim times [from, to) in ms.
class LogMaker {
 public:
  explicit LogMaker(const std::string& dir) {
    w_.open(dir + "/run.hlog", "test", logs::OpenMode::kCreateNew);
    state_id_ = w_.add_topic("hil/vehicle_state", state_type_.getName(), "");
    command_id_ = w_.add_topic("hil/rotor_command", command_type_.getName(), "");
    status_id_ = w_.add_topic("hil/controller_status", status_type_.getName(), "");
    can_id_ = w_.add_topic("hil/can_frames", can_type_.getName(), "");
  }
  // A batch of `frames` CAN frames of 8 data bytes every 2 ms (the bridge's, in HIL).
  void write_can(int from_ms, int to_ms, int frames) {
    for (int ms = from_ms; ms < to_ms; ms += 2) {
      const auto ns = static_cast<std::int64_t>(ms) * 1'000'000;
      msg::CanFrameBatch b;
      b.sim_time_ns(static_cast<std::uint64_t>(ns));
      msg::CanFrame f;
      f.len(8);
      b.frames(std::vector<msg::CanFrame>(static_cast<std::size_t>(frames), f));
      w_.write(can_id_, ns, ns, seq_, logs::serialize_sample(can_type_, b));
      write(ms, ms + 2);
    }
  }
  void write(int from_ms, int to_ms) {
    for (int ms = from_ms; ms < to_ms; ms += 2) {
      const auto ns = static_cast<std::int64_t>(ms) * 1'000'000;
      const double t = ms * 1e-3;
      msg::RotorCommand c;
      c.sim_time_ns(static_cast<std::uint64_t>(ns));
      c.controller_mode(ms < 500 ? msg::CONTROLLER_MODE_NOMINAL : msg::CONTROLLER_MODE_FAILSAFE);
      c.disabled_rotors_mask(ms < 500 ? 0u : 1u);
      c.omega_cmd_radps(std::vector<double>(6, 600.0 + ms));
      w_.write(command_id_, ns, ns, seq_, logs::serialize_sample(command_type_, c));
      msg::ControllerStatus s;
      s.sim_time_ns(static_cast<std::uint64_t>(ns));
      s.saturated_rotors_mask(ms >= 500 ? 2u : 0u);
      w_.write(status_id_, ns, ns, seq_, logs::serialize_sample(status_type_, s));
      msg::VehicleState v;
      v.sim_time_ns(static_cast<std::uint64_t>(ns));
      const Eigen::Vector3d p = p_at(t);
      v.p_W_m({p.x(), p.y(), p.z()});
      v.q_WB({1.0, 0.0, 0.0, 0.0});
      w_.write(state_id_, ns, ns, seq_++, logs::serialize_sample(state_type_, v));
      if (ms == 500) w_.write_event(ns, ns, logs::Severity::kWarning, "plant", "fault: rotor 1 failed");
    }
    w_.flush();
  }
  void close() { w_.close(); }

 private:
  logs::RunLogWriter w_;
  msg::VehicleStatePubSubType state_type_;
  msg::RotorCommandPubSubType command_type_;
  msg::ControllerStatusPubSubType status_type_;
  msg::CanFrameBatchPubSubType can_type_;
  std::uint16_t state_id_ = 0, command_id_ = 0, status_id_ = 0, can_id_ = 0;
  std::uint32_t seq_ = 0;
};

nlohmann::json frames(const RunFeed& feed, std::uint64_t since = 0, std::size_t max = 100000) {
  return nlohmann::json::parse(feed.frames_json(since, max));
}

TEST(ViewFrames, OneFramePer20msWithTheNewestSamplesAndTheErrorToTheReference) {
  const std::string dir = make_run("recorded", 1.0);
  LogMaker log(dir);
  log.write(0, 1000);
  log.close();
  RunFeed feed(dir, FeedMode::kRecorded);
  feed.poll();
  const nlohmann::json page = frames(feed);
  ASSERT_EQ(page["frames"].size(), 50u);  // t = 0, 0.02, ..., 0.98
  for (std::size_t k = 0; k < 50; ++k) {
    const nlohmann::json& f = page["frames"][k];
    const double t = 0.02 * static_cast<double>(k);
    EXPECT_EQ(f["seq"], k);
    EXPECT_NEAR(f["t"].get<double>(), t, 1e-9);
    EXPECT_NEAR(f["e_p_m"].get<double>(), (p_at(t) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-6);
    EXPECT_NEAR(f["p_W_m"][0].get<double>(), 0.1 * t, 1e-6);
    // The command written just before the state of the same tick.
    EXPECT_NEAR(f["rotor_cmd_radps"][0].get<double>(), 600.0 + 1000.0 * t, 1e-3);
    EXPECT_EQ(f["mode"], t < 0.5 - 1e-9 ? "nominal" : "failsafe") << "t = " << t;
    EXPECT_EQ(f["disabled_mask"], t < 0.5 - 1e-9 ? 0 : 1);
    EXPECT_EQ(f["saturated_mask"], t < 0.5 - 1e-9 ? 0 : 2);
    EXPECT_TRUE(f["rotor_esc_radps"].is_null());  // no ESC telemetry in this log
    EXPECT_TRUE(f["can_bus_load"].is_null());     // SIL: no bus
  }
  const nlohmann::json status = nlohmann::json::parse(feed.status_json());
  EXPECT_EQ(status["state"], "ended");
  EXPECT_EQ(status["mode"], "recorded");
  EXPECT_EQ(status["frames"], 50);
  EXPECT_EQ(status["controller_mode"], "failsafe");
  EXPECT_EQ(status["log_damaged_regions"], 0);
  const nlohmann::json events = nlohmann::json::parse(feed.events_json(0));
  ASSERT_EQ(events["events"].size(), 1u);
  EXPECT_EQ(events["events"][0]["severity"], "warning");
  EXPECT_NEAR(events["events"][0]["t"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(events["events"][0]["text"], "fault: rotor 1 failed");
  // Paging: since and max.
  const nlohmann::json part = frames(feed, 48, 10);
  EXPECT_EQ(part["frames"].size(), 2u);
  EXPECT_EQ(part["next"], 50);
  const nlohmann::json run = nlohmann::json::parse(feed.run_json());
  EXPECT_EQ(run["rotors"].size(), 6u);
  EXPECT_EQ(run["faults"][0]["text"], "rotor_fail rotor 1");
}

TEST(ViewFrames, ALiveLogIsFollowedAsItGrowsAndEndsWithTheReportsVerdict) {
  const std::string dir = make_run("live", 1.0);
  LogMaker log(dir);
  RunFeed feed(dir, FeedMode::kLive);
  log.write(0, 400);
  feed.poll();
  EXPECT_EQ(nlohmann::json::parse(feed.status_json())["state"], "flying");
  EXPECT_EQ(frames(feed)["frames"].size(), 20u);
  log.write(400, 1000);
  log.close();
  feed.poll();
  EXPECT_EQ(frames(feed)["frames"].size(), 50u);  // nothing twice, nothing missed
  EXPECT_FALSE(feed.ended());
  std::ofstream(dir + "/summary.json") << R"({"exit_reason": "completed"})";
  feed.poll();
  EXPECT_FALSE(feed.ended()) << "a drill has ended when its report is written";
  EXPECT_FALSE(feed.report_json());
  std::ofstream(dir + "/report.json") << R"({"verdict": "recovered", "peak_position_error_m": 0.1})";
  feed.poll();
  EXPECT_TRUE(feed.ended());
  const nlohmann::json status = nlohmann::json::parse(feed.status_json());
  EXPECT_EQ(status["state"], "ended");
  EXPECT_EQ(status["verdict"], "recovered");
  EXPECT_EQ(status["log_damaged_regions"], 0);
  ASSERT_TRUE(feed.report_json());
  EXPECT_EQ(nlohmann::json::parse(*feed.report_json())["verdict"], "recovered");
}

TEST(ViewFrames, AHalfWrittenTailIsReadOnceCompleteAndDamageIsCounted) {
  const std::string dir = make_run("tail", 1.0);
  LogMaker log(dir);
  // Flushed every 100 ms, as the recorder does: in format 1.2 each flush seals a chunk, the
  // unit a reader sees complete and a damaged file loses.
  for (int ms = 0; ms < 1000; ms += 100) log.write(ms, ms + 100);
  log.close();
  const std::string path = dir + "/run.hlog";
  const auto size = fs::file_size(path);
  std::string bytes(size, '\0');
  std::ifstream(path, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(size));
  // Live: the file as the recorder had written 60 % of it (the cut falls inside a record).
  const std::size_t cut = size * 6 / 10 + 3;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(cut));
  RunFeed feed(dir, FeedMode::kLive);
  feed.poll();
  const std::size_t seen = frames(feed)["frames"].size();
  EXPECT_GT(seen, 20u);
  EXPECT_LT(seen, 40u);
  EXPECT_EQ(nlohmann::json::parse(feed.status_json())["log_damaged_regions"], 0) << "an unwritten tail is no damage";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(size));
  feed.poll();
  EXPECT_EQ(frames(feed)["frames"].size(), 50u);

  // Recorded: a corrupted byte in the middle is a damaged region, counted.
  bytes[size / 2] = static_cast<char>(bytes[size / 2] ^ 0xFF);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(size));
  RunFeed recorded(dir, FeedMode::kRecorded);
  recorded.poll();
  EXPECT_EQ(nlohmann::json::parse(recorded.status_json())["log_damaged_regions"], 1);
  EXPECT_GE(frames(recorded)["frames"].size(), 45u);  // at most its chunk lost: 100 ms, 5 frames
}

TEST(ViewFrames, TheCanBusLoadIsTheWorstCaseBusTimeOfTheRecordedFramesPerSimulatedSecond) {
  const std::string dir = make_run("can", 1.0, config::Wiring::kHil);
  LogMaker log(dir);
  log.write_can(0, 1000, 6);
  log.close();
  RunFeed feed(dir, FeedMode::kRecorded);
  feed.poll();
  const nlohmann::json f = frames(feed)["frames"];
  ASSERT_EQ(f.size(), 50u);
  EXPECT_TRUE(f[0]["can_bus_load"].is_null());  // no window before the first frame
  // An 8-byte extended frame takes at worst 157 bits + 3 of interframe space (Davis et al.
  // 2007): 6 frames every 2 ms are 6 * 160 / 0.002 = 480 kbit/s, 48 % of 1 Mbit/s.
  for (std::size_t k = 1; k < f.size(); ++k) EXPECT_NEAR(f[k]["can_bus_load"].get<double>(), 0.48, 1e-9) << "frame " << k;
}

TEST(ViewFrames, TheRingHoldsAtMostItsCapacityAndCountsWhatItEvicted) {
  JsonRing ring(3);
  for (int i = 0; i < 5; ++i) ring.push(std::to_string(i));
  EXPECT_EQ(ring.evicted(), 2u);
  const nlohmann::json page = nlohmann::json::parse(ring.page("x", 0, 10));
  EXPECT_EQ(page["first_held"], 2);
  EXPECT_EQ(page["next"], 5);
  EXPECT_EQ(page["x"], nlohmann::json::parse("[2,3,4]"));
  EXPECT_EQ(nlohmann::json::parse(ring.page("x", 7, 10))["next"], 7);
  EXPECT_DOUBLE_EQ(frame_period_s(20.0, 30000), 0.02);
  EXPECT_DOUBLE_EQ(frame_period_s(3600.0, 30000), 0.12);
}

}  // namespace
}  // namespace hil::view
