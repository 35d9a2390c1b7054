// The CAN bus in a run log (hil/can_frames): the candump export in the recorded (bus) order,
// and what `hil log info` says the log holds and lacks.
#include <gtest/gtest.h>

#include <sstream>

#include "CanFramesPubSubTypes.h"
#include "hil/logs/can_frames.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/csv_export.hpp"
#include "log_command.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using cli::add_log_command;
using cli::LogOptions;
using cli::run_log;
using test::TempDir;

hil::msg::CanFrame frame(std::uint64_t t_us, std::uint32_t id, std::vector<std::uint8_t> data, bool tx, bool extended = true) {
  hil::msg::CanFrame f;
  f.timestamp_us(t_us);
  f.id(id);
  f.len(static_cast<std::uint8_t>(data.size()));
  std::array<std::uint8_t, 8> d{};
  std::copy(data.begin(), data.end(), d.begin());
  f.data(d);
  f.tx(tx);
  f.extended(extended);
  return f;
}

// Two bridge processes: batches 0, 1, 2, 4 (3 lost on the way) saying 5 frames could not be
// kept, then a restarted bridge's batches 0, 1 saying 2.
void write_bus_log(const std::string& path) {
  RunLogWriter w(test::test_config());
  w.open(path, "hil");
  hil::msg::CanFrameBatchPubSubType type;
  const auto id = w.add_topic("hil/can_frames", type.getName(), "struct CanFrameBatch {...};");
  struct B {
    std::uint32_t seq;
    std::uint64_t not_recorded;
    std::vector<hil::msg::CanFrame> frames;
  };
  const std::uint64_t t0 = 1'765'000'000'000'000ull;
  const std::vector<B> batches = {
      {0, 0, {frame(t0, 0x0704070A, {1, 2, 3, 4, 5, 6, 7, 0x80}, true), frame(t0 + 5, 0x18040A16, {9, 0xC1}, false)}},
      {1, 0, {frame(t0 + 5, 0x0800040A, {1, 0, 0, 0, 0, 0, 0xC2}, true)}},
      {2, 5, {frame(t0 + 900, 0x123, {0xAB}, false, /*extended=*/false)}},
      {4, 5, {}},
      {0, 0, {frame(t0 + 2'000'000, 0x1F01550A, {0, 0, 0, 0, 0, 0, 0, 0xC0}, true)}},
      {1, 2, {}},
  };
  std::uint32_t k = 0;
  for (const B& b : batches) {
    hil::msg::CanFrameBatch m;
    m.seq(b.seq);
    m.sim_time_ns(2'000'000ull * k);
    m.frames(b.frames);
    m.frames_not_recorded(b.not_recorded);
    ASSERT_TRUE(w.write(id, 1000 + k, static_cast<std::int64_t>(m.sim_time_ns()), k, serialize_sample(type, m)));
    ++k;
  }
  ASSERT_TRUE(w.close());
}

TEST(CanFrames, CandumpExportIsInRecordedOrderWithItsIdWidths) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_bus_log(path);
  std::ostringstream out;
  const ExportResult r = write_export(plan_export(path, "hil/can_frames", ExportFormat::kCandump), out);
  EXPECT_EQ(r.rows, 5u);
  EXPECT_EQ(out.str(),
            "(1765000000.000000) vcan0 0704070A#0102030405060780\n"
            "(1765000000.000005) vcan0 18040A16#09C1\n"
            "(1765000000.000005) vcan0 0800040A#010000000000C2\n"
            "(1765000000.000900) vcan0 123#AB\n"
            "(1765000002.000000) vcan0 1F01550A#00000000000000C0\n");
}

TEST(CanFrames, SummaryCountsWhatTheLogLacks) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_bus_log(path);
  const CanFramesSummary s = summarize_can_frames(path);
  EXPECT_TRUE(s.present);
  EXPECT_EQ(s.batches, 6u);
  EXPECT_EQ(s.frames, 5u);
  EXPECT_EQ(s.bridge_processes, 2u);
  EXPECT_EQ(s.batches_missing, 1u);
  EXPECT_EQ(s.frames_not_recorded, 5u + 2u);
  EXPECT_EQ(s.stamps_backwards, 0u);
  EXPECT_EQ(s.undecodable_batches, 0u);

  CLI::App app{"test", "hil"};
  LogOptions options;
  add_log_command(app, options);
  const char* argv[] = {"hil", "log", "info", path.c_str()};
  app.parse(4, argv);
  std::ostringstream o, e;
  EXPECT_EQ(run_log(options, o, e), 0) << e.str();
  EXPECT_NE(o.str().find("CAN frames: 5 in 6 batches; NOT RECORDED: 7 frames"), std::string::npos) << o.str();
  EXPECT_NE(o.str().find("1 batches missing"), std::string::npos) << o.str();
}

}  // namespace
}  // namespace hil::logs
