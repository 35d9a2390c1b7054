#include "log_command.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <string_view>
#include <tuple>
#include <variant>
#include <vector>

#include "hil/logs/can_frames.hpp"
#include "hil/logs/csv_export.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/logs/summary.hpp"

namespace hil::cli {

using namespace logs;  // the run log's types, by their own names

namespace {

template <typename... Args>
std::string strf(const char* format, Args... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

std::string utc_time(std::int64_t wall_ns) {
  const std::time_t t = static_cast<std::time_t>(wall_ns / 1'000'000'000);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "?";
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return strf("%s.%03d UTC", buf, static_cast<int>((wall_ns / 1'000'000) % 1000));
}

std::string rate_hz(const TopicSummary& t) {
  if (t.count < 2 || t.last_source_time_ns <= t.first_source_time_ns) return "-";
  return strf("%.1f",
              static_cast<double>(t.count - 1) / (static_cast<double>(t.last_source_time_ns - t.first_source_time_ns) * 1e-9));
}

std::string event_line(const EventRecord& e, std::uint64_t count = 1) {
  return strf("  src %10s s  %-8s %-16s ", seconds_text(e.source_time_ns).c_str(), to_string(e.severity), e.source_node.c_str()) +
         e.text + (count > 1 ? " (x" + std::to_string(count) + ")" : std::string());
}

// Event listings fold repeats: an event identical to an earlier one (node, severity, text)
// at the same source (simulated) time is counted on that earlier line, "(xN)", instead of
// listed again. Before the plant starts every node repeats its "ready" every 100 ms (about 20
// times in HIL), all at simulated time 0. The log itself keeps every record.
struct FoldedEvent {
  EventRecord event;
  std::uint64_t count = 1;
};

class EventFolder {
 public:
  // Returns true when `e` starts a new line, false when it was counted on an earlier one.
  bool add(const EventRecord& e) {
    const auto [it, inserted] =
        first_.try_emplace(std::make_tuple(e.source_time_ns, e.severity, e.source_node, e.text), lines_.size());
    if (inserted) {
      lines_.push_back({e, 1});
    } else {
      ++lines_[it->second].count;
    }
    return inserted;
  }
  void restart() { first_.clear(); }  // a new recorder session: nothing folds across it
  std::vector<FoldedEvent>& lines() { return lines_; }

 private:
  std::map<std::tuple<std::int64_t, Severity, std::string, std::string>, std::size_t> first_;
  std::vector<FoldedEvent> lines_;
};

std::string session_line(const SessionSummary& s, const SessionSummary* previous) {
  if (!s.start_seen) return "  (records before the first intact SESSION record)";
  std::string line = strf("  #%u  %s, at %s, pid %u", s.start.session_id, to_string(s.start.start),
                          utc_time(s.start.wall_time_ns).c_str(), s.start.writer_pid);
  if (s.start.truncated_bytes > 0) {
    line += strf(", cut a %llu-byte partial tail", static_cast<unsigned long long>(s.start.truncated_bytes));
  }
  line += strf("\n       %llu records, %llu samples, source %s .. %s s", static_cast<unsigned long long>(s.records),
               static_cast<unsigned long long>(s.data_records), seconds_text(s.first_source_time_ns).c_str(),
               seconds_text(s.last_source_time_ns).c_str());
  if (previous != nullptr && previous->last_recv_time_ns != kNoTime && s.first_recv_time_ns != kNoTime) {
    line += "\n       gap before it: " + seconds_text(s.first_recv_time_ns - previous->last_recv_time_ns) + " s receive time";
    if (previous->last_source_time_ns != kNoTime && s.first_source_time_ns != kNoTime) {
      line += ", " + seconds_text(s.first_source_time_ns - previous->last_source_time_ns) + " s source time";
    }
  }
  return line;
}

// The CAN bus of a HIL run: what the log holds, and what it lacks and why.
void print_can_frames(std::ostream& out, const LogSummary& s) {
  bool any = false;
  for (const TopicSummary& t : s.topics) any |= t.type_name == "hil::msg::CanFrameBatch";
  if (!any) return;
  const CanFramesSummary c = summarize_can_frames(s.path);
  out << "\nCAN frames: " << c.frames << " in " << c.batches << " batches";
  if (c.frames_not_recorded == 0 && c.batches_missing == 0) {
    out << "; none missing\n";
  } else {
    out << "; NOT RECORDED: " << c.frames_not_recorded << " frames (counted by the bridge: failed DDS writes, socket overruns), "
        << c.batches_missing << " batches missing (sequence gaps)\n";
  }
  if (c.undecodable_batches > 0) out << "  " << c.undecodable_batches << " batches did not decode\n";
  if (c.stamps_backwards > 0) out << "  " << c.stamps_backwards << " frames stamped before the frame before them\n";
}

int run_info(const LogOptions& o, std::ostream& out) {
  // Every event (to fold repeats before listing the first max_events lines).
  const LogSummary s = summarize_run_log(o.file, std::numeric_limits<std::size_t>::max());
  out << "run log: " << s.path << " (" << s.file_size_bytes << " bytes, format " << s.header.version_major << "."
      << s.header.version_minor << ")\n";
  if (s.read.header_damaged) {
    out << "header: DAMAGED (label and creation time unknown)\n";
  } else {
    out << "label: \"" << s.header.label << "\"\ncreated: " << utc_time(s.header.created_wall_time_ns) << "\n";
  }
  out << "clean close: " << (s.clean_close ? "yes" : "no");
  if (s.clean_close) {
    out << (s.index_consistent ? " (index present and consistent)" : " (index DISAGREES: " + s.index_mismatch + ")");
  } else {
    out << " (no index: the recorder did not close the log; read by scanning)";
  }
  out << "\n";
  out << "time span: source " << seconds_text(s.min_source_time_ns) << " .. " << seconds_text(s.max_source_time_ns) << " s";
  if (s.min_source_time_ns != kNoTime) out << " (" << seconds_text(s.max_source_time_ns - s.min_source_time_ns) << " s)";
  out << ", " << s.data_count << " samples, " << s.event_count << " events\n";
  if (s.read.chunks > 0) {  // format 1.2
    out << strf("chunks: %llu, %.1f MB of records in %.1f MB (%.1f x)\n", static_cast<unsigned long long>(s.read.chunks),
                1e-6 * static_cast<double>(s.read.chunk_raw_bytes), 1e-6 * static_cast<double>(s.read.chunk_bytes),
                static_cast<double>(s.read.chunk_raw_bytes) / static_cast<double>(std::max<std::uint64_t>(s.read.chunk_bytes, 1)));
  }

  out << "\ntopics: " << s.topics.size() << "\n";
  if (!s.topics.empty()) {
    out << strf("  %3s  %-24s %-28s %9s %12s %12s %9s\n", "id", "name", "type", "samples", "first src s", "last src s",
                "mean Hz");
  }
  for (const TopicSummary& t : s.topics) {
    out << strf("  %3u  %-24s %-28s %9llu %12s %12s %9s\n", t.topic_id, t.name.c_str(), t.schema_seen ? t.type_name.c_str() : "?",
                static_cast<unsigned long long>(t.count), seconds_text(t.first_source_time_ns).c_str(),
                seconds_text(t.last_source_time_ns).c_str(), rate_hz(t).c_str());
  }

  print_can_frames(out, s);

  // Format 1.1: the documents a re-run needs (docs/replay.md).
  out << "\nattachments: " << s.attachments.size()
      << (s.attachments.empty() ? " (a re-run needs config.yaml and airframe.yaml)" : "") << "\n";
  for (const AttachmentSummary& a : s.attachments) {
    out << strf("  %-24s %9llu bytes\n", a.name.c_str(), static_cast<unsigned long long>(a.bytes));
  }

  out << "\nsessions: " << s.sessions.size() << (s.sessions.size() > 1 ? " (the recorder was restarted)" : "") << "\n";
  for (std::size_t k = 0; k < s.sessions.size(); ++k) {
    out << session_line(s.sessions[k], k > 0 ? &s.sessions[k - 1] : nullptr) << "\n";
  }

  EventFolder folder;
  for (const EventRecord& e : s.events) folder.add(e);
  const std::vector<FoldedEvent>& lines = folder.lines();
  const std::size_t listed = std::min<std::size_t>(lines.size(), o.max_events);
  out << "\nevents: " << s.event_count;
  if (lines.size() < s.events.size()) out << ", " << (s.events.size() - lines.size()) << " repeats folded";
  if (listed < lines.size()) out << " (first " << listed << " listed)";
  out << "\n";
  for (std::size_t k = 0; k < listed; ++k) out << event_line(lines[k].event, lines[k].count) << "\n";

  out << "\n";
  print_damage(out, s.read);
  return 0;
}

int run_events(const LogOptions& o, std::ostream& out) {
  RunLogReader reader;
  reader.open(o.file);
  Record record;
  // In file order: session markers (as text) and event lines (index into the folder's lines).
  std::vector<std::variant<std::string, std::size_t>> items;
  EventFolder folder;
  std::uint64_t total = 0;
  while (reader.next(record)) {
    if (const auto* session = std::get_if<SessionRecord>(&record.body)) {
      folder.restart();
      if (session->start != SessionStart::kNew) {
        items.emplace_back("  --- session " + std::to_string(session->session_id) + ": " + to_string(session->start) + ", at " +
                           utc_time(session->wall_time_ns));
      }
    } else if (const auto* event = std::get_if<EventRecord>(&record.body)) {
      ++total;
      if (folder.add(*event)) items.emplace_back(folder.lines().size() - 1);
    }
  }
  const std::size_t lines = folder.lines().size();
  std::size_t listed = 0;
  for (const auto& item : items) {
    if (const auto* text = std::get_if<std::string>(&item)) {
      out << *text << "\n";
    } else if (o.events_max == 0 || listed < o.events_max) {
      const FoldedEvent& f = folder.lines()[std::get<std::size_t>(item)];
      out << event_line(f.event, f.count) << "\n";
      ++listed;
    }
  }
  out << total << " events" << (lines < total ? ", " + std::to_string(total - lines) + " repeats folded" : std::string())
      << (listed < lines ? " (" + std::to_string(listed) + " listed)" : std::string()) << "\n";
  if (reader.stats().damaged_region_count > 0) {
    out << "note: " << reader.stats().damaged_region_count << " damaged regions skipped (see hil log info)\n";
  }
  return 0;
}

int run_export(const LogOptions& o, std::ostream& out, std::ostream& err) {
  if (o.topic.empty()) {
    err << "hil log export: error: --topic is required\n";
    return 2;
  }
  const ExportPlan plan = plan_export(o.file, o.topic,
                                      o.candump ? ExportFormat::kCandump
                                      : o.raw   ? ExportFormat::kRawHex
                                                : ExportFormat::kCsv);
  ExportResult result;
  if (o.out_path.empty()) {
    result = write_export(plan, out);
  } else {
    std::ofstream file(o.out_path, std::ios::binary | std::ios::trunc);
    if (!file) {
      err << "hil log export: error: cannot write '" << o.out_path << "'\n";
      return 2;
    }
    result = write_export(plan, file);
    file.close();
    if (!file) {
      err << "hil log export: error: writing '" << o.out_path << "' failed\n";
      return 2;
    }
    err << "hil log export: " << result.rows << " rows of topic '" << o.topic << "' (" << plan.type_name << ") written to "
        << o.out_path << "\n";
  }
  if (result.undecodable_samples > 0) {
    err << "hil log export: warning: " << result.undecodable_samples << " samples of '" << o.topic << "' did not decode as "
        << plan.type_name << " and were skipped\n";
  }
  if (result.read.damaged_region_count > 0) {
    err << "hil log export: note: " << result.read.damaged_region_count << " damaged regions of '" << o.file
        << "' were skipped (see hil log info)\n";
  }
  return 0;
}

}  // namespace

void add_log_command(CLI::App& app, LogOptions& o) {
  CLI::App* log = app.add_subcommand("log", "Inspect run logs written by the ground station: summary, events, CSV export.");
  log->require_subcommand(1);

  CLI::App* info = log->add_subcommand(
      "info", "Summary: topics, sample counts, time span, recorder sessions, events, damaged regions, clean close");
  info->add_option("file", o.file, "Run log file")->required();
  info->add_option("--events", o.max_events, "Number of events to list (default 20)");
  info->callback([&o] { o.action = "info"; });

  CLI::App* events = log->add_subcommand("events", "List the events (and recorder restarts) in file order");
  events->add_option("file", o.file, "Run log file")->required();
  events->add_option("--max", o.events_max, "List at most this many (default 0 = all)");
  events->callback([&o] { o.action = "events"; });

  CLI::App* exp = log->add_subcommand("export", "Write one topic's samples as CSV (decoded columns, or --raw hex)");
  exp->add_option("file", o.file, "Run log file")->required();
  exp->add_option("--topic", o.topic, "Topic name (see hil log info)")->required();
  CLI::Option* csv = exp->add_flag("--csv", o.csv, "Decoded columns by type (default)");
  CLI::Option* raw = exp->add_flag("--raw", o.raw, "The serialized payload in hex, for any type");
  csv->excludes(raw);
  CLI::Option* candump = exp->add_flag("--candump", o.candump,
                                       "The raw CAN frames of a HIL run (topic hil/can_frames) as a candump -L log,\n"
                                       "which canplayer replays onto a bus");
  candump->excludes(csv)->excludes(raw);
  exp->add_option("--out", o.out_path, "Output file (default: standard output)");
  exp->callback([&o] { o.action = "export"; });
}

int run_log(const LogOptions& o) { return run_log(o, std::cout, std::cerr); }

int run_log(const LogOptions& o, std::ostream& out, std::ostream& err) {
  try {
    if (o.action == "info") return run_info(o, out);
    if (o.action == "events") return run_events(o, out);
    if (o.action == "export") return run_export(o, out, err);
    err << "hil log: error: give a subcommand: info, events or export\n";
    return 2;
  } catch (const LogError& e) {
    err << "hil log " << o.action << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "hil log " << o.action << ": error: " << o.file << ": " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hil::cli
