// Format 1.1 ATTACHMENT records: the documents a re-run needs carried in the log.
#include <gtest/gtest.h>

#include <sstream>

#include "hil/logs/summary.hpp"
#include "log_command.hpp"
#include "record_codec.hpp"
#include "test_util.hpp"

namespace hil::logs {
namespace {

using cli::add_log_command;
using cli::LogOptions;
using cli::run_log;
using test::TempDir;

std::vector<AttachmentRecord> attachments_of(const std::string& path) {
  RunLogReader reader;
  reader.open(path);
  std::vector<AttachmentRecord> found;
  Record r;
  while (reader.next(r)) {
    if (const auto* a = std::get_if<AttachmentRecord>(&r.body)) found.push_back(*a);
  }
  return found;
}

// Index of the first occurrence of `needle` in the file's bytes.
std::size_t find_in(const std::vector<std::uint8_t>& bytes, const std::string& needle) {
  const auto it = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
  if (it == bytes.end()) throw std::runtime_error("'" + needle + "' not in the file");
  return static_cast<std::size_t>(it - bytes.begin());
}

void write_log_with_attachments(const std::string& path) {
  RunLogWriter w(test::test_config());
  w.open(path, "attachments");
  const auto id = w.add_topic("t", "y", "");
  EXPECT_TRUE(w.attach("config.yaml", "seed: 7\nduration_s: 2\n"));
  EXPECT_TRUE(w.attach("empty", ""));
  for (std::uint32_t k = 0; k < 5; ++k) w.write(id, k, k, k, test::sample_bytes(k));
  EXPECT_TRUE(w.attach("airframe.yaml", std::string(70000, 'a')));  // larger than a flush
  w.close();
}

TEST(Attachments, RoundTripInFileOrderWithSummaryAndVersion1_2) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log_with_attachments(path);
  const auto found = attachments_of(path);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].name, "config.yaml");
  EXPECT_EQ(found[0].content, "seed: 7\nduration_s: 2\n");
  EXPECT_EQ(found[1].name, "empty");
  EXPECT_EQ(found[1].content, "");
  EXPECT_EQ(found[2].name, "airframe.yaml");
  EXPECT_EQ(found[2].content, std::string(70000, 'a'));

  const LogSummary s = summarize_run_log(path);
  EXPECT_EQ(s.header.version_major, 1);
  EXPECT_EQ(s.header.version_minor, 2);
  ASSERT_EQ(s.attachments.size(), 3u);
  EXPECT_EQ(s.attachments[0].bytes, 22u);
  EXPECT_EQ(s.attachments[2].bytes, 70000u);
  EXPECT_EQ(s.data_count, 5u);
  EXPECT_TRUE(s.clean_close);
  EXPECT_TRUE(s.index_consistent) << s.index_mismatch;
  EXPECT_EQ(s.read.attachment_records, 3u);
  EXPECT_EQ(s.read.unknown_records, 0u);
  EXPECT_EQ(s.read.damaged_region_count, 0u);
}

TEST(Attachments, PayloadIsStr16NameThenStr32Content) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "");
    w.attach("ab", "xyz");
    w.close();
  }
  const auto bytes = test::read_bytes(path);
  // FORMAT.md: type 7, payload u16 2 "ab" u32 3 "xyz" (11 bytes).
  const std::vector<std::uint8_t> payload = {2, 0, 'a', 'b', 3, 0, 0, 0, 'x', 'y', 'z'};
  const std::size_t at = find_in(bytes, "ab\x03");
  const std::size_t record = at - 2 - 12;  // u16 name length, 12-byte record header
  EXPECT_EQ(bytes[record + 0], 0xD7);
  EXPECT_EQ(bytes[record + 2], 7);
  EXPECT_EQ(bytes[record + 4], 11);
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), bytes.begin() + static_cast<std::ptrdiff_t>(record + 12)));
}

TEST(Attachments, A1_0FileWithoutAttachmentsStillReads) {
  TempDir dir;
  const std::string path = dir.file("old.hlog");
  {
    RunLogWriter w(test::test_config());
    w.open(path, "old");
    const auto id = w.add_topic("t", "y", "");
    for (std::uint32_t k = 0; k < 4; ++k) w.write(id, k, k, k, test::sample_bytes(k));
    w.close();
  }
  // Make it a 1.0 file: minor version 0 and the header CRC recomputed.
  auto bytes = test::read_bytes(path);
  bytes[10] = 0;
  const std::uint32_t header_bytes = detail::load_u32(&bytes[12]);
  detail::store_u32(&bytes[header_bytes - 4], detail::crc32_of(bytes.data(), header_bytes - 4));
  test::write_bytes(path, bytes);

  const LogSummary s = summarize_run_log(path);
  EXPECT_EQ(s.header.version_minor, 0);
  EXPECT_FALSE(s.read.header_damaged);
  EXPECT_TRUE(s.attachments.empty());
  EXPECT_EQ(s.data_count, 4u);
  EXPECT_EQ(s.read.damaged_region_count, 0u);
  EXPECT_TRUE(s.clean_close);
}

TEST(Attachments, ADamagedAttachmentIsReportedAndTheRestReads) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log_with_attachments(path);
  auto bytes = test::read_bytes(path);
  bytes[find_in(bytes, "seed: 7") + 3] ^= 0x01;  // inside config.yaml's content
  test::write_bytes(path, bytes);

  const auto found = attachments_of(path);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].name, "empty");
  EXPECT_EQ(found[1].name, "airframe.yaml");
  const LogSummary s = summarize_run_log(path);
  ASSERT_EQ(s.read.damaged_region_count, 1u);
  EXPECT_EQ(s.read.damaged[0].reason, "record CRC mismatch");
  EXPECT_EQ(s.data_count, 5u);
}

TEST(Attachments, AnAppenderLearnsWhichAttachmentsTheFileHas) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log_with_attachments(path);
  RunLogWriter w(test::test_config());
  const AppendInfo info = w.open(path, "restarted", OpenMode::kAppend);
  EXPECT_TRUE(info.appended);
  EXPECT_EQ(info.attachments, (std::vector<std::string>{"config.yaml", "empty", "airframe.yaml"}));
  w.close();
  EXPECT_EQ(attachments_of(path).size(), 3u);  // the append kept them, added none
}

TEST(Attachments, WriterRefusesWhenClosedOrTheNameIsTooLong) {
  TempDir dir;
  RunLogWriter w(test::test_config());
  EXPECT_FALSE(w.attach("config.yaml", "x"));
  EXPECT_EQ(w.stats().rejected_records, 1u);
  w.open(dir.file("run.hlog"), "");  // (counts from here)
  EXPECT_FALSE(w.attach(std::string(70000, 'n'), "x"));
  EXPECT_EQ(w.stats().rejected_records, 1u);
}

TEST(Attachments, LogInfoListsNameAndBytes) {
  TempDir dir;
  const std::string path = dir.file("run.hlog");
  write_log_with_attachments(path);
  CLI::App app{"test", "hil"};
  LogOptions options;
  add_log_command(app, options);
  std::vector<const char*> argv = {"hil", "log", "info", path.c_str()};
  app.parse(static_cast<int>(argv.size()), argv.data());
  std::ostringstream out, err;
  ASSERT_EQ(run_log(options, out, err), 0) << err.str();
  const std::string text = out.str();
  EXPECT_NE(text.find("format 1.2"), std::string::npos) << text;
  EXPECT_NE(text.find("attachments: 3"), std::string::npos) << text;
  EXPECT_NE(text.find("config.yaml                     22 bytes"), std::string::npos) << text;
  EXPECT_NE(text.find("airframe.yaml                70000 bytes"), std::string::npos) << text;
}

}  // namespace
}  // namespace hil::logs
