// Round trips, writer behaviour (flushing, errors, locking) and reader errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "hil/logs/summary.hpp"
#include "record_codec.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using test::fingerprint;
using test::read_all;
using test::sample_bytes;
using test::TempDir;

bool is_content(const std::string& fp) {
  return fp.rfind("SCHEMA", 0) == 0 || fp.rfind("DATA", 0) == 0 || fp.rfind("EVENT", 0) == 0;
}

std::vector<std::string> content_only(const std::vector<std::string>& fps) {
  std::vector<std::string> out;
  for (const auto& fp : fps) {
    if (is_content(fp)) out.push_back(fp);
  }
  return out;
}

std::string expect_log_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const LogError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no LogError thrown";
  return "";
}

TEST(RunLog, RoundTripOfManyRecords) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  WriterConfig config = test::test_config();
  config.sync_interval_bytes = 4096;
  std::vector<std::string> expected;
  {
    RunLogWriter w(config);
    const AppendInfo info = w.open(path, "round trip");
    EXPECT_FALSE(info.appended);
    const char* names[] = {"vehicle_state", "rotor_command", "esc_telemetry"};
    std::uint16_t ids[3];
    for (int t = 0; t < 3; ++t) {
      ids[t] = w.add_topic(names[t], std::string("hil::msg::T") + std::to_string(t), "struct T { long x; };");
      ASSERT_EQ(ids[t], t);
      expected.push_back("SCHEMA " + std::to_string(t) + " " + names[t] + " hil::msg::T" + std::to_string(t) +
                         " struct T { long x; };");
    }
    for (std::uint32_t k = 0; k < 20000; ++k) {
      const std::uint16_t topic = ids[k % 3];
      const auto bytes = sample_bytes(k);
      const std::int64_t recv = 1'000'000'000 + k * 1000;
      const std::int64_t src = static_cast<std::int64_t>(k) * 2'000'000 - 5;  // negative first: signed encoding
      ASSERT_TRUE(w.write(topic, recv, src, k, bytes));
      expected.push_back("DATA " + std::to_string(topic) + " " + std::to_string(recv) + " " + std::to_string(src) + " " +
                         std::to_string(k) + " " + test::hex(bytes));
      if (k % 400 == 0) {
        const std::string text = "event " + std::to_string(k) + ", with \"quotes\"";
        ASSERT_TRUE(w.write_event(recv, src, Severity::kWarning, "controller", text));
        expected.push_back("EVENT " + std::to_string(recv) + " " + std::to_string(src) + " WARNING controller " + text);
      }
    }
    const WriterStats stats = w.stats();
    EXPECT_EQ(stats.rejected_records, 0u);
    EXPECT_EQ(stats.dropped_records, 0u);
    EXPECT_GT(stats.sync_markers, 100u);
    ASSERT_TRUE(w.close());
  }
  const auto all = read_all(path);
  EXPECT_EQ(content_only(all.records), expected);
  EXPECT_EQ(all.stats.damaged_region_count, 0u);
  EXPECT_EQ(all.stats.bytes_skipped, 0u);
  EXPECT_TRUE(all.stats.index_present);
  EXPECT_EQ(all.stats.data_records, 20000u);
  EXPECT_EQ(all.stats.event_records, 50u);
  EXPECT_EQ(all.stats.session_records, 1u);
  EXPECT_EQ(all.stats.index_records, 1u);

  const LogSummary s = summarize_run_log(path, 5);
  EXPECT_EQ(s.header.label, "round trip");
  EXPECT_TRUE(s.clean_close);
  EXPECT_TRUE(s.index_consistent) << s.index_mismatch;
  ASSERT_EQ(s.topics.size(), 3u);
  EXPECT_EQ(s.topics[0].name, "vehicle_state");
  EXPECT_EQ(s.topics[0].count, 6667u);
  EXPECT_EQ(s.topics[0].first_source_time_ns, -5);
  EXPECT_EQ(s.topics[2].last_source_time_ns, 19997LL * 2'000'000 - 5);
  EXPECT_EQ(s.topics[1].first_recv_time_ns, 1'000'001'000);
  EXPECT_EQ(s.event_count, 50u);
  EXPECT_EQ(s.events.size(), 5u);
  ASSERT_EQ(s.sessions.size(), 1u);
  EXPECT_EQ(s.sessions[0].start.start, SessionStart::kNew);
  EXPECT_EQ(s.min_source_time_ns, -5);
}

TEST(RunLog, IndexSyncOffsetsAreSeekable) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  WriterConfig config = test::test_config();
  config.sync_interval_bytes = 1000;
  {
    RunLogWriter w(config);
    w.open(path, "seek");
    const auto id = w.add_topic("t", "hil::msg::X", "");
    for (std::uint32_t k = 0; k < 2000; ++k) ASSERT_TRUE(w.write(id, k, k * 10, k, sample_bytes(k)));
    ASSERT_TRUE(w.close());
  }
  RunLogReader reader;
  reader.open(path);
  ASSERT_TRUE(reader.index().has_value());
  const IndexRecord index = *reader.index();
  ASSERT_GT(index.syncs.size(), 50u);
  ASSERT_EQ(index.topics.size(), 1u);
  EXPECT_EQ(index.topics[0].count, 2000u);
  EXPECT_EQ(index.topics[0].last_source_time_ns, 19990);
  std::int64_t previous_max = kNoTime;
  for (const SyncIndexEntry& sync : index.syncs) {
    reader.seek(sync.offset);
    Record r;
    ASSERT_TRUE(reader.next(r));
    ASSERT_EQ(r.type, RecordType::kSync);
    EXPECT_EQ(r.offset, sync.offset);
    EXPECT_EQ(std::get<SyncRecord>(r.body).max_source_time_ns, sync.max_source_time_ns);
    EXPECT_GE(sync.max_source_time_ns, previous_max);  // monotone: a seek aid by source time
    previous_max = sync.max_source_time_ns;
  }
  EXPECT_EQ(reader.stats().damaged_region_count, 0u);
}

// Explicit little-endian layout (FORMAT.md), checked byte by byte.
TEST(RunLog, FileStartsWithDocumentedBytes) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "ab");
    ASSERT_TRUE(w.close());
  }
  const auto b = test::read_bytes(path);
  ASSERT_GT(b.size(), 60u);
  const std::vector<std::uint8_t> magic = {0x89, 'H', 'I', 'L', 'L', 'O', 'G', '\n'};
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + 8), magic);
  EXPECT_EQ(b[8], 1);  // major, LE
  EXPECT_EQ(b[9], 0);
  EXPECT_EQ(b[10], 2);   // minor (1.1: ATTACHMENT records, 1.2: CHUNK)
  EXPECT_EQ(b[12], 32);  // header bytes = 30 + label
  EXPECT_EQ(b[13], 0);
  EXPECT_EQ(b[24], 2);  // label length
  EXPECT_EQ(b[26], 'a');
  EXPECT_EQ(b[32], 0xD7);  // first record: magic, SESSION
  EXPECT_EQ(b[33], 0x4C);
  EXPECT_EQ(b[34], static_cast<std::uint8_t>(RecordType::kSession));
  EXPECT_EQ(detail::load_u32(&b[40]), detail::crc32_of(&b[32], 8));
  const std::vector<std::uint8_t> trailer_magic = {0x89, 'H', 'I', 'L', 'E', 'N', 'D', '\n'};
  EXPECT_EQ(std::vector<std::uint8_t>(b.end() - 8, b.end()), trailer_magic);
}

TEST(RunLogWriter, AddTopicReturnsExistingIds) {
  TempDir dir;
  RunLogWriter w(test::test_config());
  w.open(dir.file("a.hillog"), "");
  EXPECT_EQ(w.add_topic("state", "hil::msg::VehicleState", "idl"), 0);
  EXPECT_EQ(w.add_topic("cmd", "hil::msg::RotorCommand", "idl"), 1);
  EXPECT_EQ(w.add_topic("state", "hil::msg::VehicleState", "idl"), 0);
  EXPECT_EQ(w.add_topic("state", "hil::msg::Other", "idl"), 2);  // same name, other type
  EXPECT_TRUE(w.close());
  const auto all = read_all(dir.file("a.hillog"));
  EXPECT_EQ(all.stats.schema_records, 3u);
}

TEST(RunLogWriter, HotPathRejectsAndCountsInsteadOfThrowing) {
  TempDir dir;
  RunLogWriter w(test::test_config());
  const std::vector<std::uint8_t> bytes = {1, 2, 3};
  EXPECT_FALSE(w.write(0, 0, 0, 0, bytes));  // not open
  EXPECT_EQ(w.add_topic("x", "y", ""), kInvalidTopicId);
  w.open(dir.file("a.hillog"), "");
  const auto id = w.add_topic("x", "y", "");
  EXPECT_FALSE(w.write(static_cast<std::uint16_t>(id + 1), 0, 0, 0, bytes));  // unknown topic
  EXPECT_FALSE(w.write(kInvalidTopicId, 0, 0, 0, bytes));
  const std::unique_ptr<std::uint8_t[]> huge(new std::uint8_t[kMaxPayloadBytes]);  // untouched pages: cheap
  EXPECT_FALSE(w.write(id, 0, 0, 0, {huge.get(), kMaxPayloadBytes}));              // with the data header: too large
  EXPECT_FALSE(w.write_event(0, 0, Severity::kInfo, std::string(70000, 'n'), "text"));
  EXPECT_EQ(w.add_topic(std::string(70000, 'n'), "y", ""), kInvalidTopicId);
  EXPECT_TRUE(w.write(id, 0, 0, 0, bytes));
  EXPECT_EQ(w.stats().rejected_records, 5u);  // since open(): stats are per opened file
  EXPECT_TRUE(w.close());
  EXPECT_FALSE(w.write(id, 0, 0, 0, bytes));  // closed
  EXPECT_TRUE(w.close());                     // closing twice is harmless
  EXPECT_EQ(read_all(dir.file("a.hillog")).stats.data_records, 1u);
}

TEST(RunLogWriter, OpenErrorsNameThePath) {
  TempDir dir;
  RunLogWriter w;
  const std::string missing_dir = dir.file("no/such/dir/run.hillog");
  EXPECT_NE(expect_log_error([&] { w.open(missing_dir, ""); }).find(missing_dir), std::string::npos);

  const std::string path = dir.file("run.hillog");
  w.open(path, "first");
  RunLogWriter second;
  const std::string exists = expect_log_error([&] { second.open(path, ""); });
  EXPECT_NE(exists.find("already exists"), std::string::npos) << exists;
  const std::string locked = expect_log_error([&] { second.open(path, "", OpenMode::kAppend); });
  EXPECT_NE(locked.find("is being written by another writer"), std::string::npos) << locked;
  EXPECT_NE(locked.find(path), std::string::npos);
  const std::string reopen = expect_log_error([&] { w.open(path, ""); });
  EXPECT_NE(reopen.find("already open"), std::string::npos);
  EXPECT_TRUE(w.close());

  const std::string text = dir.file("notes.txt");
  test::write_bytes(text, std::vector<std::uint8_t>(100, 'x'));
  const std::string not_log = expect_log_error([&] { second.open(text, "", OpenMode::kAppend); });
  EXPECT_NE(not_log.find("not a run log"), std::string::npos) << not_log;
  EXPECT_NE(not_log.find(text), std::string::npos);
  EXPECT_EQ(test::read_bytes(text).size(), 100u);  // untouched

  second.open(path, "again", OpenMode::kOverwrite);
  EXPECT_TRUE(second.close());
  EXPECT_EQ(summarize_run_log(path).header.label, "again");
}

// flush_interval is the maximum age of buffered data (run_log_writer.hpp): with no further
// call to the writer, each record is in the file within it, plus the flusher thread's wake-up
// and this test's polling (kWakeUp: generous for a loaded machine, and still well below a
// missed flush, which would be a whole further interval late). Records are written at
// different phases of the flusher's cycle.
TEST(RunLogWriter, BackgroundFlushBoundsTheAgeOfBufferedData) {
  using Clock = std::chrono::steady_clock;
  constexpr auto kInterval = std::chrono::milliseconds(100), kWakeUp = std::chrono::milliseconds(50);
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  WriterConfig config;
  config.flush_interval = kInterval;
  RunLogWriter w(config);
  w.open(path, "");
  const auto id = w.add_topic("t", "y", "");
  Clock::duration worst{};
  for (std::uint32_t k = 0; k < 6; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5 + 31 * k));
    const auto written = Clock::now();
    ASSERT_TRUE(w.write(id, k, k, k, sample_bytes(k)));
    std::uint64_t data_records = 0;
    while (data_records <= k && Clock::now() - written < std::chrono::seconds(2)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      data_records = read_all(path).stats.data_records;
    }
    const auto age = Clock::now() - written;
    ASSERT_EQ(data_records, k + 1) << "record " << k << " not in the file after 2 s";
    EXPECT_LE(age, kInterval + kWakeUp) << "record " << k << " reached the file after "
                                        << std::chrono::duration<double, std::milli>(age).count() << " ms";
    worst = std::max(worst, age);
  }
  std::printf("measure: oldest buffered record reached the file after %.1f ms (flush interval %lld ms)\n",
              std::chrono::duration<double, std::milli>(worst).count(), static_cast<long long>(kInterval.count()));
  EXPECT_TRUE(w.close());
}

TEST(RunLogWriter, FlushesWhenTheBufferFills) {
  TempDir dir;
  WriterConfig config = test::test_config();
  config.flush_bytes = 4096;
  config.flush_interval = std::chrono::hours(1);
  RunLogWriter w(config);
  w.open(dir.file("a.hillog"), "");
  const auto id = w.add_topic("t", "y", "");
  const std::uint64_t after_open = w.stats().bytes_written;
  for (std::uint32_t k = 0; k < 100; ++k) ASSERT_TRUE(w.write(id, k, k, k, sample_bytes(k)));
  const WriterStats stats = w.stats();
  EXPECT_GT(stats.bytes_written, after_open + 4096);
  EXPECT_TRUE(w.close());
}

TEST(RunLogWriter, ConcurrentWritersLoseNothing) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  RunLogWriter w;  // background flusher on
  w.open(path, "threads");
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    const auto id = w.add_topic("t" + std::to_string(t), "y", "");
    threads.emplace_back([&w, id] {
      for (std::uint32_t k = 0; k < 5000; ++k) w.write(id, k, k, k, sample_bytes(k));
    });
  }
  for (auto& th : threads) th.join();
  ASSERT_TRUE(w.close());
  const LogSummary s = summarize_run_log(path);
  EXPECT_TRUE(s.index_consistent) << s.index_mismatch;
  ASSERT_EQ(s.topics.size(), 4u);
  for (const auto& t : s.topics) EXPECT_EQ(t.count, 5000u);
  EXPECT_EQ(s.read.damaged_region_count, 0u);
}

TEST(RunLogReader, ErrorsNameTheFile) {
  TempDir dir;
  RunLogReader r;
  const std::string missing = dir.file("missing.hillog");
  std::string msg = expect_log_error([&] { r.open(missing); });
  EXPECT_NE(msg.find("cannot open run log '" + missing + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("No such file"), std::string::npos) << msg;

  const std::string empty = dir.file("empty.hillog");
  test::write_bytes(empty, {});
  msg = expect_log_error([&] { r.open(empty); });
  EXPECT_NE(msg.find("'" + empty + "' is not a run log: the file is empty"), std::string::npos) << msg;

  const std::string text = dir.file("text.csv");
  test::write_bytes(text, std::vector<std::uint8_t>(64, 'a'));
  msg = expect_log_error([&] { r.open(text); });
  EXPECT_NE(msg.find("'" + text + "' is not a run log (bad magic bytes)"), std::string::npos) << msg;

  msg = expect_log_error([&] { r.open(dir.file("")); });  // a directory
  EXPECT_NE(msg.find("cannot open run log"), std::string::npos) << msg;

  const std::string future = dir.file("future.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(future, "");
    w.close();
  }
  auto bytes = test::read_bytes(future);
  bytes[8] = 2;
  test::write_bytes(future, bytes);
  msg = expect_log_error([&] { r.open(future); });
  EXPECT_NE(msg.find("format version 2.2; this reader reads version 1.x"), std::string::npos) << msg;
}

TEST(RunLogReader, DamagedHeaderStillYieldsTheRecords) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "label to damage");
    const auto id = w.add_topic("t", "y", "");
    for (std::uint32_t k = 0; k < 10; ++k) w.write(id, k, k, k, sample_bytes(k));
    w.close();
  }
  const auto intact = read_all(path);
  auto bytes = test::read_bytes(path);
  bytes[28] ^= 0x40;  // inside the label
  test::write_bytes(path, bytes);
  const auto damaged = read_all(path);
  EXPECT_TRUE(damaged.stats.header_damaged);
  EXPECT_EQ(damaged.records, intact.records);
  ASSERT_EQ(damaged.stats.damaged_region_count, 1u);  // the header's bytes after the magic
  EXPECT_EQ(damaged.stats.damaged[0].offset, 8u);
}

TEST(RunLogReader, SkipsIntactRecordsOfUnknownType) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "");
    w.add_topic("t", "y", "");
    w.close();
  }
  const auto before = read_all(path);
  auto bytes = test::read_bytes(path);
  const std::size_t header_bytes = detail::kFileHeaderFixedBytes;  // empty label
  std::vector<std::uint8_t> future_record;
  const std::size_t start = detail::begin_record(future_record);
  detail::put_u32(future_record, 0xDEADBEEF);
  detail::end_record(future_record, start, static_cast<RecordType>(77));
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(header_bytes), future_record.begin(), future_record.end());
  test::write_bytes(path, bytes);  // (the trailer's index offset is now stale: read by scanning)
  const auto after = read_all(path);
  EXPECT_EQ(after.stats.unknown_records, 1u);
  EXPECT_EQ(after.stats.damaged_region_count, 1u);  // only the stale trailer at the end
  EXPECT_EQ(after.records, before.records);
}

}  // namespace
}  // namespace hil::logs
