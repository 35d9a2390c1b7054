// Summary of a run log from one full verifying scan: what `hil log info` prints, and what a
// restarted recorder needs to append (topics, counts, sync points, where the records end).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "hil/logs/format.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::logs {

struct TopicSummary {
  std::uint16_t topic_id = kInvalidTopicId;
  bool schema_seen = false;  // false: data of a topic whose SCHEMA record was damaged
  std::string name;
  std::string type_name;
  std::string definition;
  std::uint64_t count = 0;
  std::uint64_t sample_bytes = 0;
  // In file order (not min/max): a restarted plant may restart its clock.
  std::int64_t first_source_time_ns = kNoTime;
  std::int64_t last_source_time_ns = kNoTime;
  std::int64_t first_recv_time_ns = kNoTime;
  std::int64_t last_recv_time_ns = kNoTime;
};

// One writer session: the file's first writer, then one per append by a restarted recorder.
struct SessionSummary {
  bool start_seen = false;  // false: records before any intact SESSION record
  SessionRecord start;
  std::uint64_t offset = 0;
  std::uint64_t records = 0;
  std::uint64_t data_records = 0;
  std::uint64_t event_records = 0;
  std::int64_t first_recv_time_ns = kNoTime;
  std::int64_t last_recv_time_ns = kNoTime;
  std::int64_t first_source_time_ns = kNoTime;
  std::int64_t last_source_time_ns = kNoTime;
};

// A document the log carries (format 1.1 ATTACHMENT record).
struct AttachmentSummary {
  std::string name;
  std::uint64_t bytes = 0;   // content length
  std::uint64_t offset = 0;  // file offset of the record
};

struct LogSummary {
  std::string path;
  std::uint64_t file_size_bytes = 0;
  FileHeader header;
  std::vector<TopicSummary> topics;  // ascending topic id
  std::uint64_t data_count = 0;
  std::uint64_t event_count = 0;
  std::vector<EventRecord> events;  // the first max_events, in file order
  std::vector<SessionSummary> sessions;
  std::vector<SyncIndexEntry> syncs;
  std::vector<AttachmentSummary> attachments;  // in file order
  std::int64_t min_source_time_ns = kNoTime;   // over all data records
  std::int64_t max_source_time_ns = kNoTime;
  ReadStats read;
  bool clean_close = false;       // INDEX + trailer present at the end
  bool index_consistent = false;  // the index agrees with the scanned records
  std::string index_mismatch;     // first disagreement, when not consistent
  // End of the last intact record other than the INDEX: where an appender continues
  // (header end when there are none; the file size when even the header is damaged).
  std::uint64_t end_of_records_offset = 0;
};

// Throws LogError (from RunLogReader::open) when the file cannot be read as a run log.
LogSummary summarize_run_log(const std::string& path, std::size_t max_events = 20);

// Topics of the summary with that name (several if a type changed between sessions).
std::vector<const TopicSummary*> find_topics(const LogSummary& summary, std::string_view name);

// A log time as seconds with 3 decimals ("12.345"), "-" for kNoTime: the one spelling of a
// time in what `hil log` and `hil replay` print.
std::string seconds_text(std::int64_t ns);

// The damaged regions a read skipped, one line each after a count ("damaged regions: none"),
// every line after `indent`: `hil log info` and the replay summaries print them so.
void print_damage(std::ostream& out, const ReadStats& read, const std::string& indent = "");

}  // namespace hil::logs
