// Format 1.2 chunks: the bytes on disk against FORMAT.md (decompressed with libzstd here, not
// through the reader), damage inside a chunk whose framing is intact, the time bound of a
// chunk, and appends that keep a 1.1 file in its own layout.
#include <gtest/gtest.h>
#include <zlib.h>
#include <zstd.h>

#include <thread>

#include "hil/logs/summary.hpp"
#include "record_codec.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using test::read_all;
using test::sample_bytes;
using test::TempDir;

std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24);
}

std::uint32_t zcrc(const std::uint8_t* p, std::size_t n) { return static_cast<std::uint32_t>(::crc32(0, p, static_cast<uInt>(n))); }

struct RawRecord {
  std::size_t offset;
  std::uint8_t type;
  std::uint32_t payload_bytes;
};

// The top-level records of an intact file, walked by their framing (FORMAT.md), CRCs checked.
std::vector<RawRecord> walk(const std::vector<std::uint8_t>& b, std::size_t end) {
  std::vector<RawRecord> out;
  std::size_t at = le32(b, 12);  // header_bytes
  while (at + 12 <= end) {
    EXPECT_EQ(b[at], 0xD7);
    EXPECT_EQ(b[at + 1], 0x4C);
    EXPECT_EQ(le32(b, at + 8), zcrc(&b[at], 8));
    const std::uint32_t n = le32(b, at + 4);
    EXPECT_EQ(le32(b, at + 12 + n), zcrc(&b[at], 12 + n));
    out.push_back({at, b[at + 2], n});
    at += 16 + n;
  }
  return out;
}

void write_log(const std::string& path, const WriterConfig& config, std::uint32_t n) {
  RunLogWriter w(config);
  w.open(path, "chunks");
  const auto id = w.add_topic("t", "hil::msg::T", "struct T {};");
  for (std::uint32_t k = 0; k < n; ++k) ASSERT_TRUE(w.write(id, 1000 + k, 10 * k, k, sample_bytes(k)));
  ASSERT_TRUE(w.write_event(5, 6, Severity::kInfo, "gs", "done"));
  ASSERT_TRUE(w.close());
}

TEST(Chunks, LayoutOnDiskIsAsFormatMdSays) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log(path, test::chunked_config(4096), 500);
  const auto b = test::read_bytes(path);
  EXPECT_EQ(b[8] | b[9] << 8, 1);   // major
  EXPECT_EQ(b[10] | b[11] << 8, 2);  // minor: 1.2
  const auto records = walk(b, b.size() - kTrailerBytes);
  std::uint64_t data = 0, chunks = 0, zstd_chunks = 0;
  std::uint8_t previous = 0;
  for (const RawRecord& r : records) {
    // Only SESSION, SYNC, CHUNK and INDEX stand alone; each CHUNK right behind its SYNC.
    EXPECT_TRUE(r.type == 5 || r.type == 4 || r.type == 8 || r.type == 6) << int(r.type);
    if (r.type == 8) {
      EXPECT_EQ(previous, 4);
      ++chunks;
      const std::uint8_t* p = &b[r.offset + 12];
      ASSERT_LE(p[0], 1);  // 1 zstd, 0 stored (a chunk that did not shrink, e.g. the lone SCHEMA)
      zstd_chunks += p[0];
      const std::uint32_t count = le32(b, r.offset + 13), raw_bytes = le32(b, r.offset + 17), raw_crc = le32(b, r.offset + 21);
      EXPECT_LE(raw_bytes, 4096u);
      std::vector<std::uint8_t> raw(raw_bytes);
      if (p[0] == 1) {
        ASSERT_EQ(ZSTD_decompress(raw.data(), raw.size(), p + 13, r.payload_bytes - 13), raw_bytes);
      } else {
        ASSERT_EQ(r.payload_bytes - 13, raw_bytes);
        std::copy(p + 13, p + 13 + raw_bytes, raw.begin());
      }
      EXPECT_EQ(zcrc(raw.data(), raw.size()), raw_crc);
      std::size_t at = 0;
      std::uint32_t seen = 0;
      while (at < raw.size()) {  // u8 type, u32 length, payload
        if (raw[at] == 2) {
          ++data;
          EXPECT_EQ(le32(raw, at + 5 + 18), data - 1);  // seq of the DATA payload, in order
        }
        at += 5 + le32(raw, at + 1);
        ++seen;
      }
      EXPECT_EQ(at, raw.size());
      EXPECT_EQ(seen, count);
    }
    previous = r.type;
  }
  EXPECT_EQ(data, 500u);
  EXPECT_GT(chunks, 5u);
  EXPECT_GT(zstd_chunks, 0u);  // (a chunk sealed small by the flush interval may not shrink: stored)
}

// The chunk's CRC is made to match damaged compressed bytes: framing intact, content not.
TEST(Chunks, DamageInsideACompressedChunkLosesThatChunkExactly) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log(path, test::chunked_config(2048), 600);
  auto b = test::read_bytes(path);
  const auto full = read_all(path);
  const auto records = walk(b, b.size() - kTrailerBytes);
  std::vector<RawRecord> chunks;
  for (const RawRecord& r : records) {
    if (r.type == 8) chunks.push_back(r);
  }
  ASSERT_GT(chunks.size(), 4u);
  const RawRecord victim = chunks[chunks.size() / 2];
  const std::uint32_t victim_records = le32(b, victim.offset + 13);
  for (std::size_t k = 0; k < 8; ++k) b[victim.offset + 12 + 13 + 10 + k] ^= 0x5A;
  const std::uint32_t crc = zcrc(&b[victim.offset], 12 + victim.payload_bytes);
  for (int k = 0; k < 4; ++k) b[victim.offset + 12 + victim.payload_bytes + k] = static_cast<std::uint8_t>(crc >> (8 * k));
  test::write_bytes(path, b);

  const auto got = read_all(path);
  EXPECT_EQ(got.records.size(), full.records.size() - victim_records);
  ASSERT_EQ(got.stats.damaged_region_count, 1u);
  const DamagedRegion& region = got.stats.damaged[0];
  EXPECT_EQ(region.offset, victim.offset);
  EXPECT_EQ(region.length_bytes, 16u + victim.payload_bytes);
  EXPECT_EQ(region.reason.rfind("chunk content damaged: ", 0), 0u) << region.reason;
  EXPECT_TRUE(region.records_lost_exact);
  EXPECT_EQ(region.approx_records_lost, victim_records);
  EXPECT_TRUE(got.stats.index_present);
}

// A truncated file says how many records the cut chunk held (from its header).
TEST(Chunks, CutChunkAtTheEndCountsItsRecords) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log(path, test::chunked_config(2048), 300);
  auto b = test::read_bytes(path);
  const auto records = walk(b, b.size() - kTrailerBytes);
  RawRecord last{};
  for (const RawRecord& r : records) {
    if (r.type == 8) last = r;
  }
  test::write_bytes(path, b, last.offset + 40);
  const auto got = read_all(path);
  ASSERT_EQ(got.stats.damaged_region_count, 1u);
  EXPECT_TRUE(got.stats.truncated_tail);
  EXPECT_EQ(got.stats.damaged[0].offset, last.offset);
  EXPECT_EQ(got.stats.damaged[0].approx_records_lost, le32(b, last.offset + 13));
}

// A chunk ends at every flush: with the background flusher its records reach the file
// within the flush interval, compressed.
TEST(Chunks, BackgroundFlusherSealsWithinTheFlushInterval) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  WriterConfig config;  // the recorder's defaults
  config.fsync_on_close = false;
  RunLogWriter w(config);
  w.open(path, "live");
  const auto id = w.add_topic("t", "hil::msg::T", "");
  for (std::uint32_t k = 0; k < 50; ++k) ASSERT_TRUE(w.write(id, k, k, k, sample_bytes(k)));
  std::this_thread::sleep_for(config.flush_interval * 3);
  const LogSummary s = summarize_run_log(path);
  ASSERT_EQ(s.topics.size(), 1u);
  EXPECT_EQ(s.topics[0].count, 50u);
  EXPECT_EQ(s.read.damaged_region_count, 0u);
  EXPECT_GE(w.stats().chunks, 1u);
  EXPECT_TRUE(w.close());
}

TEST(Chunks, AppendKeepsA11FileInItsOwnLayoutAndA12FileChunked) {
  TempDir dir;
  for (const bool old : {true, false}) {
    const std::string path = dir.file(old ? "old.hlog" : "new.hlog");
    write_log(path, old ? test::test_config() : test::chunked_config(1024), 100);
    if (old) {  // minor version 1 and the header CRC recomputed: a 1.1 writer's file
      auto b = test::read_bytes(path);
      b[10] = 1;
      const std::uint32_t hb = le32(b, 12), crc = zcrc(b.data(), hb - 4);
      for (int k = 0; k < 4; ++k) b[hb - 4 + k] = static_cast<std::uint8_t>(crc >> (8 * k));
      test::write_bytes(path, b);
    }
    RunLogWriter w(test::chunked_config(1024));
    w.open(path, "append", OpenMode::kAppend);
    const auto id = w.add_topic("t", "hil::msg::T", "struct T {};");
    for (std::uint32_t k = 0; k < 100; ++k) ASSERT_TRUE(w.write(id, 5000 + k, 10 * k, k, sample_bytes(k)));
    EXPECT_EQ(w.stats().chunks > 0, !old);
    ASSERT_TRUE(w.close());
    const LogSummary s = summarize_run_log(path);
    EXPECT_TRUE(s.index_consistent) << s.index_mismatch;
    EXPECT_EQ(s.header.version_minor, old ? 1 : 2);
    ASSERT_EQ(s.topics.size(), 1u);
    EXPECT_EQ(s.topics[0].count, 200u);
    EXPECT_EQ(s.sessions.size(), 2u);
  }
}

// The same records, read back from chunks, as from records framed one by one.
TEST(Chunks, ChunkedAndPlainLogsReadTheSameRecords) {
  TempDir dir;
  write_log(dir.file("plain.hlog"), test::test_config(), 3000);
  write_log(dir.file("chunked.hlog"), test::chunked_config(256 * 1024), 3000);
  auto content = [](const test::ReadAll& all) {
    std::vector<std::string> out;
    for (const std::string& fp : all.records) {
      if (fp.rfind("SYNC", 0) != 0) out.push_back(fp);  // markers differ by layout
    }
    return out;
  };
  const auto plain = read_all(dir.file("plain.hlog"));
  const auto chunked = read_all(dir.file("chunked.hlog"));
  EXPECT_EQ(content(chunked), content(plain));
  EXPECT_LT(std::filesystem::file_size(dir.file("chunked.hlog")) * 3, std::filesystem::file_size(dir.file("plain.hlog")));
}

}  // namespace
}  // namespace hil::logs
