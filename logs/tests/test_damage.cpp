// Damaged logs: truncation at every byte, random corruption, bit flips, lost pages, and a
// bounded fuzz loop over random and mutated files (no crash, no endless loop, honest stats).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <random>

#include "hil/logs/summary.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using test::read_all;
using test::sample_bytes;
using test::TempDir;

// Each test runs on both layouts: records framed one by one, and 1.2 compressed chunks
// (where a record's span is its chunk's, and damage costs the chunk).
class Damage : public ::testing::TestWithParam<bool> {
 protected:
  bool chunked() const { return GetParam(); }
  // A small clean log with frequent sync markers (chunks of that size).
  void write_small_log(const std::string& path, std::uint32_t n_data, std::size_t sync_interval_bytes);
};

void Damage::write_small_log(const std::string& path, std::uint32_t n_data, std::size_t sync_interval_bytes) {
  WriterConfig config = chunked() ? test::chunked_config(sync_interval_bytes) : test::test_config();
  config.sync_interval_bytes = sync_interval_bytes;
  RunLogWriter w(config);
  w.open(path, "damage test");
  const auto a = w.add_topic("a", "hil::msg::A", "struct A {};");
  const auto b = w.add_topic("b", "hil::msg::B", "struct B {};");
  for (std::uint32_t k = 0; k < n_data; ++k) {
    ASSERT_TRUE(w.write(k % 2 ? a : b, 1000 + k, 10 * k, k, sample_bytes(k)));
    if (k % 10 == 5) {
      ASSERT_TRUE(w.write_event(1000 + k, 10 * k, Severity::kError, "plant", "event " + std::to_string(k)));
    }
  }
  ASSERT_TRUE(w.close());
  EXPECT_EQ(w.stats().chunks > 0, chunked());
  if (chunked() && sync_interval_bytes >= 1024) {
    EXPECT_LT(w.stats().chunk_record_bytes, w.stats().chunk_raw_bytes);  // they did compress (smaller ones may not)
  }
}

struct Span {
  std::uint64_t begin;
  std::uint64_t end;
};

// Records of the intact file with their byte spans.
std::vector<Span> spans_of(const test::ReadAll& all) {
  std::vector<Span> spans;
  for (std::size_t i = 0; i < all.ends.size(); ++i) spans.push_back({all.begins[i], all.ends[i]});
  return spans;
}

TEST_P(Damage, TruncatedAtEveryByteOffsetRecoversEveryWholeRecord) {
  TempDir dir;
  const std::string path = dir.file("full.hillog");
  write_small_log(path, 30, 200);
  const auto bytes = test::read_bytes(path);
  const auto full = read_all(path);
  ASSERT_TRUE(full.stats.index_present);
  RunLogReader probe;
  probe.open(path);
  const std::uint64_t first_record = probe.header().header_bytes;

  const std::string cut_path = dir.file("cut.hillog");
  test::write_bytes(cut_path, bytes);
  for (std::size_t cut = bytes.size(); cut-- > 0;) {  // shortening in place with truncate(2)
    SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(bytes.size()));
    ASSERT_EQ(::truncate(cut_path.c_str(), static_cast<off_t>(cut)), 0);
    if (cut < 8) {
      RunLogReader r;
      EXPECT_THROW(r.open(cut_path), LogError);
      continue;
    }
    const auto got = read_all(cut_path);
    std::vector<std::string> expected;
    std::uint64_t last_end = cut >= first_record ? first_record : 8;
    for (std::size_t i = 0; i < full.records.size(); ++i) {
      if (full.ends[i] <= cut) {
        expected.push_back(full.records[i]);
        last_end = full.ends[i];
      }
    }
    ASSERT_EQ(got.records, expected);
    EXPECT_FALSE(got.stats.index_present);
    EXPECT_EQ(got.stats.header_damaged, cut < first_record);
    EXPECT_EQ(got.stats.bytes_skipped, cut - last_end);
    EXPECT_LE(got.stats.damaged_region_count, 1u);
    if (got.stats.damaged_region_count == 1) {
      EXPECT_TRUE(got.stats.truncated_tail);
      EXPECT_EQ(got.stats.damaged[0].offset, last_end);
    }
  }
}

// The records whose bytes differ between `a` and `b`.
std::vector<bool> changed_records(const std::vector<Span>& spans, const std::vector<std::uint8_t>& a,
                                  const std::vector<std::uint8_t>& b) {
  std::vector<bool> changed(spans.size(), false);
  for (std::size_t i = 0; i < spans.size(); ++i) {
    for (std::uint64_t k = spans[i].begin; k < spans[i].end; ++k) {
      if (a[k] != b[k]) {
        changed[i] = true;
        break;
      }
    }
  }
  return changed;
}

TEST_P(Damage, RandomCorruptionInTheMiddleIsSkippedAndReported) {
  TempDir dir;
  const std::string path = dir.file("full.hillog");
  write_small_log(path, 3000, 1024);
  const auto bytes = test::read_bytes(path);
  const auto full = read_all(path);
  const auto spans = spans_of(full);
  const std::string bad_path = dir.file("bad.hillog");
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 60; ++trial) {
    auto bad = bytes;
    const std::size_t length = 1 + rng() % 600;
    const std::size_t offset = bytes.size() / 4 + rng() % (bytes.size() / 2);
    for (std::size_t k = offset; k < offset + length; ++k) bad[k] = static_cast<std::uint8_t>(rng());
    test::write_bytes(bad_path, bad);
    const auto changed = changed_records(spans, bytes, bad);
    std::vector<std::string> expected;
    std::uint64_t n_changed = 0;
    for (std::size_t i = 0; i < spans.size(); ++i) {
      if (changed[i]) {
        ++n_changed;
      } else {
        expected.push_back(full.records[i]);
      }
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + std::to_string(length) + " bytes at " + std::to_string(offset));
    const auto got = read_all(bad_path);
    ASSERT_EQ(got.records, expected);  // every untouched record, in order, nothing invented
    if (n_changed == 0) continue;
    ASSERT_EQ(got.stats.damaged_region_count, 1u);
    const DamagedRegion& region = got.stats.damaged[0];
    EXPECT_LE(region.offset, offset);
    EXPECT_GE(region.offset + region.length_bytes, offset + 1);
    EXPECT_TRUE(region.records_lost_exact);  // a SYNC marker follows in the same session
    EXPECT_EQ(region.approx_records_lost, n_changed);
    EXPECT_FALSE(got.stats.truncated_tail);
    EXPECT_TRUE(got.stats.index_present);  // the footer itself is intact
    const LogSummary s = summarize_run_log(bad_path);
    EXPECT_FALSE(s.index_consistent);  // ...and disagrees with what could be read
  }
}

// ...that record alone, or in 1.2 the records of its chunk.
TEST_P(Damage, BitFlipInAPayloadLosesExactlyThatRecord) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  write_small_log(path, 200, 1024);
  auto bytes = test::read_bytes(path);
  const auto full = read_all(path);
  const auto spans = spans_of(full);
  std::size_t victim = 150;  // some DATA record in the middle
  while (full.records[victim].rfind("DATA", 0) != 0) ++victim;
  std::uint64_t sharing = 0;       // records in the victim's span (its chunk)
  for (const Span& span : spans) sharing += span.begin == spans[victim].begin ? 1 : 0;
  EXPECT_EQ(sharing > 1, chunked());
  bytes[spans[victim].begin + 20] ^= 0x08;
  test::write_bytes(path, bytes);
  const auto got = read_all(path);
  EXPECT_EQ(got.records.size(), full.records.size() - sharing);
  ASSERT_EQ(got.stats.damaged_region_count, 1u);
  EXPECT_EQ(got.stats.damaged[0].offset, spans[victim].begin);
  EXPECT_EQ(got.stats.damaged[0].length_bytes, spans[victim].end - spans[victim].begin);
  EXPECT_EQ(got.stats.damaged[0].approx_records_lost, sharing);
  EXPECT_TRUE(got.stats.damaged[0].records_lost_exact);
  EXPECT_EQ(got.stats.damaged[0].reason, "record CRC mismatch");
}

TEST_P(Damage, LostPageOfZerosIsSkipped) {
  TempDir dir;
  const std::string path = dir.file("run.hillog");
  write_small_log(path, 2000, 4096);
  auto bytes = test::read_bytes(path);
  const auto full = read_all(path);
  const auto spans = spans_of(full);
  const auto original = bytes;
  std::fill(bytes.begin() + 8192, bytes.begin() + 12288, 0);
  test::write_bytes(path, bytes);
  const auto changed = changed_records(spans, original, bytes);
  const auto got = read_all(path);
  std::size_t kept = 0;
  for (bool c : changed) kept += c ? 0 : 1;
  EXPECT_EQ(got.records.size(), kept);
  ASSERT_EQ(got.stats.damaged_region_count, 1u);
  EXPECT_GE(got.stats.bytes_skipped, 4096u);
}

// Reads a file to its end however damaged; checks the stats are self-consistent.
void read_without_crash(const std::string& path, std::uint64_t size) {
  RunLogReader r;
  try {
    r.open(path);
  } catch (const LogError&) {
    return;  // not a run log: a clear error is a fine answer
  }
  Record record;
  std::uint64_t n = 0;
  std::uint64_t units = 0;  // records and chunks: what occupies the file's bytes
  std::uint64_t unit_bytes = 0;
  std::uint64_t in_unit = 0;
  std::uint64_t last_offset = ~0ull;
  while (r.next(record)) {
    ++n;
    if (!record.in_chunk || record.offset != last_offset) {
      ++units;
      unit_bytes += record.size_bytes;
      in_unit = 0;
    }
    last_offset = record.offset;
    ASSERT_LE(units, size / kRecordOverheadBytes + 1) << "more records than could fit";
    ASSERT_LE(++in_unit, kMaxPayloadBytes / kInnerRecordHeaderBytes) << "more records than a chunk holds";
  }
  EXPECT_FALSE(r.next(record));  // stays at the end
  EXPECT_LE(r.stats().bytes_skipped + unit_bytes, size);
  EXPECT_EQ(r.stats().records, n);
}

TEST_P(Damage, FuzzRandomAndMutatedFilesNeverCrash) {
  TempDir dir;
  const std::string valid_path = dir.file("valid.hillog");
  write_small_log(valid_path, 300, 512);
  const auto valid = test::read_bytes(valid_path);
  const std::string path = dir.file("fuzz.hillog");
  std::mt19937_64 rng(2024);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  int iterations = 0;
  int appended = 0;
  while (std::chrono::steady_clock::now() < deadline && iterations < 10000) {
    ++iterations;
    std::vector<std::uint8_t> bytes;
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0) {  // random bytes, sometimes behind a valid magic
      bytes.resize(rng() % 4096);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
      if (rng() % 2 && bytes.size() >= 8) std::copy(kFileMagic.begin(), kFileMagic.end(), bytes.begin());
    } else if (kind == 1) {  // random record magics everywhere: worst case for the scanner
      bytes.assign(valid.begin(), valid.begin() + 64);
      for (int k = 0; k < 2000; ++k) {
        const auto r = rng();
        bytes.push_back(r % 3 == 0 ? kRecordMagic[0] : r % 3 == 1 ? kRecordMagic[1] : static_cast<std::uint8_t>(r >> 8));
      }
    } else {  // a valid log with flips, cuts, inserts, duplicated or deleted chunks
      bytes = valid;
      const int edits = 1 + static_cast<int>(rng() % 8);
      for (int e = 0; e < edits && !bytes.empty(); ++e) {
        const std::size_t at = rng() % bytes.size();
        const std::size_t len = std::min<std::size_t>(1 + rng() % 200, bytes.size() - at);
        switch (rng() % 5) {
          case 0: bytes[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
          case 1: bytes.resize(at); break;
          case 2: bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), len, static_cast<std::uint8_t>(rng())); break;
          case 3: {
            const std::vector<std::uint8_t> chunk(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                                                  bytes.begin() + static_cast<std::ptrdiff_t>(at + len));
            bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(rng() % bytes.size()), chunk.begin(), chunk.end());
            break;
          }
          default:
            bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.begin() + static_cast<std::ptrdiff_t>(at + len));
            break;
        }
      }
    }
    test::write_bytes(path, bytes);
    read_without_crash(path, bytes.size());
    if (HasFatalFailure()) return;
    // A restarted recorder must be able to continue any readable log, however damaged.
    if (kind >= 2 && iterations % 4 == 0) {
      RunLogWriter w(chunked() ? test::chunked_config(512) : test::test_config());
      try {
        w.open(path, "append", OpenMode::kAppend);
      } catch (const LogError&) {
        continue;
      }
      const auto id = w.add_topic("a", "hil::msg::A", "struct A {};");
      ASSERT_NE(id, kInvalidTopicId);
      ASSERT_TRUE(w.write(id, 1, 2, 3, sample_bytes(3)));
      ASSERT_TRUE(w.close());
      ++appended;
      const LogSummary s = summarize_run_log(path);
      EXPECT_TRUE(s.clean_close);
      EXPECT_FALSE(s.read.truncated_tail);
      ASSERT_FALSE(s.sessions.empty());
      EXPECT_EQ(s.sessions.back().data_records, 1u);
    }
  }
  EXPECT_GT(iterations, 200);
  EXPECT_GT(appended, 10);
}

INSTANTIATE_TEST_SUITE_P(Layouts, Damage, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Chunked" : "Plain"; });

}  // namespace
}  // namespace hil::logs
