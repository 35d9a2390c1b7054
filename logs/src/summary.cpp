#include "hil/logs/summary.hpp"

#include <cstdio>
#include <map>
#include <ostream>

namespace hil::logs {

namespace {

void note_time(std::int64_t t, std::int64_t& first, std::int64_t& last) {
  if (first == kNoTime) first = t;
  last = t;
}

SessionSummary& current_session(LogSummary& s, std::uint64_t offset) {
  if (s.sessions.empty()) {
    SessionSummary implicit;
    implicit.offset = offset;
    s.sessions.push_back(implicit);
  }
  return s.sessions.back();
}

std::string check_index(const IndexRecord& index, const LogSummary& s) {
  if (index.event_count != s.event_count) {
    return "events: index " + std::to_string(index.event_count) + ", records " + std::to_string(s.event_count);
  }
  if (index.session_count != s.sessions.size()) {
    return "sessions: index " + std::to_string(index.session_count) + ", records " + std::to_string(s.sessions.size());
  }
  if (index.syncs.size() != s.syncs.size()) {
    return "sync markers: index " + std::to_string(index.syncs.size()) + ", records " + std::to_string(s.syncs.size());
  }
  std::map<std::uint16_t, std::uint64_t> scanned;
  for (const TopicSummary& t : s.topics) scanned[t.topic_id] = t.count;
  for (const TopicIndexEntry& e : index.topics) {
    const auto it = scanned.find(e.topic_id);
    const std::uint64_t count = it == scanned.end() ? 0 : it->second;
    if (count != e.count) {
      return "topic " + std::to_string(e.topic_id) + ": index " + std::to_string(e.count) + " samples, records " +
             std::to_string(count);
    }
  }
  return "";
}

using TopicsById = std::map<std::uint16_t, TopicSummary>;

void note_schema(const SchemaRecord& schema, TopicsById& topics) {
  TopicSummary& t = topics[schema.topic_id];
  t.topic_id = schema.topic_id;
  t.schema_seen = true;
  t.name = schema.topic_name;
  t.type_name = schema.type_name;
  t.definition = schema.definition;
}

// A sample: its topic's, its session's and the whole log's counts and time spans.
void note_data(const DataRecord& data, TopicsById& topics, SessionSummary& session, LogSummary& s) {
  TopicSummary& t = topics[data.topic_id];
  t.topic_id = data.topic_id;
  ++t.count;
  t.sample_bytes += data.payload.size();
  note_time(data.source_time_ns, t.first_source_time_ns, t.last_source_time_ns);
  note_time(data.recv_time_ns, t.first_recv_time_ns, t.last_recv_time_ns);
  note_time(data.source_time_ns, session.first_source_time_ns, session.last_source_time_ns);
  note_time(data.recv_time_ns, session.first_recv_time_ns, session.last_recv_time_ns);
  ++session.data_records;
  ++s.data_count;
  if (s.min_source_time_ns == kNoTime || data.source_time_ns < s.min_source_time_ns) {
    s.min_source_time_ns = data.source_time_ns;
  }
  if (s.max_source_time_ns == kNoTime || data.source_time_ns > s.max_source_time_ns) {
    s.max_source_time_ns = data.source_time_ns;
  }
}

// One record read in file order into the summary (a SESSION record starts a session).
void note_record(const Record& record, TopicsById& topics, std::size_t max_events, LogSummary& s) {
  if (record.type != RecordType::kIndex) s.end_of_records_offset = record.offset + record.size_bytes;
  if (record.type == RecordType::kSession) {
    SessionSummary session;
    session.start_seen = true;
    session.start = std::get<SessionRecord>(record.body);
    session.offset = record.offset;
    s.sessions.push_back(session);
  }
  SessionSummary& session = current_session(s, record.offset);
  ++session.records;
  switch (record.type) {
    case RecordType::kSchema: note_schema(std::get<SchemaRecord>(record.body), topics); break;
    case RecordType::kData: note_data(std::get<DataRecord>(record.body), topics, session, s); break;
    case RecordType::kEvent: {
      const auto& event = std::get<EventRecord>(record.body);
      ++s.event_count;
      ++session.event_records;
      if (s.events.size() < max_events) s.events.push_back(event);
      break;
    }
    case RecordType::kSync: {
      const auto& sync = std::get<SyncRecord>(record.body);
      s.syncs.push_back({record.offset, sync.max_source_time_ns});
      break;
    }
    case RecordType::kAttachment: {
      const auto& a = std::get<AttachmentRecord>(record.body);
      s.attachments.push_back({a.name, a.content.size(), record.offset});
      break;
    }
    case RecordType::kSession:
    case RecordType::kIndex:
    case RecordType::kChunk: break;  // a CHUNK is never returned: its records are
  }
}

}  // namespace

LogSummary summarize_run_log(const std::string& path, std::size_t max_events) {
  RunLogReader reader;
  reader.open(path);
  LogSummary s;
  s.path = path;
  s.file_size_bytes = reader.file_size_bytes();
  s.header = reader.header();
  s.end_of_records_offset = reader.stats().header_damaged ? s.file_size_bytes : s.header.header_bytes;

  TopicsById topics;
  Record record;
  while (reader.next(record)) note_record(record, topics, max_events, s);
  for (auto& [id, t] : topics) {
    if (!t.schema_seen) t.name = "<unknown topic " + std::to_string(id) + ">";
    s.topics.push_back(std::move(t));
  }
  s.read = reader.stats();
  s.clean_close = reader.index().has_value();
  if (s.clean_close) {
    s.index_mismatch = check_index(*reader.index(), s);
    s.index_consistent = s.index_mismatch.empty();
  }
  return s;
}

std::vector<const TopicSummary*> find_topics(const LogSummary& summary, std::string_view name) {
  std::vector<const TopicSummary*> found;
  for (const TopicSummary& t : summary.topics) {
    if (t.name == name) found.push_back(&t);
  }
  return found;
}

std::string seconds_text(std::int64_t ns) {
  if (ns == kNoTime) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(ns) * 1e-9);
  return buf;
}

void print_damage(std::ostream& out, const ReadStats& read, const std::string& indent) {
  if (read.damaged_region_count == 0) {
    out << indent << "damaged regions: none\n";
    return;
  }
  out << indent << "damaged regions: " << read.damaged_region_count << " (" << read.bytes_skipped << " bytes skipped, ~"
      << read.approx_records_lost << " records lost)\n";
  for (const DamagedRegion& r : read.damaged) {
    out << indent << "  offset " << r.offset << ": " << r.length_bytes << " bytes, " << (r.records_lost_exact ? "" : "~")
        << r.approx_records_lost << " records (" << r.reason << ")\n";
  }
  if (read.damaged.size() < read.damaged_region_count) {
    out << indent << "  ... " << (read.damaged_region_count - read.damaged.size()) << " more\n";
  }
}

}  // namespace hil::logs
