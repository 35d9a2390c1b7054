// `hil replay RUN` (play): every recorded DATA sample republished on DDS with its recorded
// topic and type name, byte for byte, in simulated-time order, paced by simulated time x
// --rate, with the replay's clock on hil/clock (docs/replay.md "Play").
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "ClockPubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/raw_writer.hpp"
#include "hil/dds/topics.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/replay/replay.hpp"

namespace hil::replay {

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::int64_t kClockPeriodNs = 10'000'000;  // hil/clock at least every 10 ms of simulated time
constexpr auto kDiscoveryWait = 5s;                  // for the readers of every topic before the first sample

struct Sample {
  std::int64_t source_time_ns = 0;
  std::size_t offset = 0;  // into Recording::bytes
  std::uint32_t size = 0;
  int topic = 0;  // index into Recording::topics
};

struct PlayedTopic {
  std::string name, type;
  std::uint32_t max_bytes = 0;
  std::uint64_t recorded = 0, in_window = 0, published = 0, failed = 0;
  bool selected = true;
  std::unique_ptr<dds::RawWriter> writer;
  int readers = 0;
};

struct Recording {
  std::string path;
  std::vector<PlayedTopic> topics;
  std::vector<std::uint8_t> bytes;  // every sample's payload, back to back
  std::vector<Sample> samples;      // the samples to play, in play order
  std::uint64_t no_schema = 0;      // DATA of a topic id without a SCHEMA (lost to damage)
  std::uint64_t type_conflict = 0;  // DATA of a topic name recorded again with another type
  std::uint64_t filtered = 0, outside_window = 0;
  logs::ReadStats read;
};

std::string log_path_of(const std::string& run) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) return (fs::path(run) / "run.hlog").string();
  return run;
}

// Reads every intact DATA record; the payloads are copied, the play order is computed here.
bool load(const ReplayOptions& o, Recording& rec, std::ostream& err) {
  rec.path = log_path_of(o.run);
  logs::RunLogReader reader;
  try {
    reader.open(rec.path);
  } catch (const std::exception& e) {
    err << "hil replay: " << e.what() << "\n";
    return false;
  }
  std::map<std::uint16_t, int> topic_of_id;  // -1: conflicting type
  std::map<std::string, int> topic_of_name;
  std::vector<Sample> all;
  logs::Record record;
  while (reader.next(record)) {
    if (const auto* schema = std::get_if<logs::SchemaRecord>(&record.body)) {
      const auto it = topic_of_name.find(schema->topic_name);
      if (it == topic_of_name.end()) {
        topic_of_name[schema->topic_name] = static_cast<int>(rec.topics.size());
        topic_of_id[schema->topic_id] = static_cast<int>(rec.topics.size());
        PlayedTopic& t = rec.topics.emplace_back();
        t.name = schema->topic_name;
        t.type = schema->type_name;
      } else {
        // One DDS topic has one type: a name recorded again with another type is not played.
        topic_of_id[schema->topic_id] = rec.topics[static_cast<size_t>(it->second)].type == schema->type_name ? it->second : -1;
      }
    } else if (const auto* data = std::get_if<logs::DataRecord>(&record.body)) {
      const auto it = topic_of_id.find(data->topic_id);
      if (it == topic_of_id.end()) {
        ++rec.no_schema;
        continue;
      }
      if (it->second < 0) {
        ++rec.type_conflict;
        continue;
      }
      PlayedTopic& t = rec.topics[static_cast<size_t>(it->second)];
      ++t.recorded;
      all.push_back({data->source_time_ns, rec.bytes.size(), static_cast<std::uint32_t>(data->payload.size()), it->second});
      rec.bytes.insert(rec.bytes.end(), data->payload.begin(), data->payload.end());
    }
  }
  rec.read = reader.stats();

  // --topics: every name must be recorded.
  if (!o.topics.empty()) {
    std::set<std::string> wanted(o.topics.begin(), o.topics.end());
    for (const std::string& name : wanted) {
      if (topic_of_name.count(name) == 0) {
        std::string names;
        for (const PlayedTopic& t : rec.topics) names += (names.empty() ? "" : ", ") + t.name;
        err << "hil replay: --topics: no topic '" << name << "' in " << rec.path
            << " (recorded: " << (names.empty() ? "none" : names) << ")\n";
        return false;
      }
    }
    for (PlayedTopic& t : rec.topics) t.selected = wanted.count(t.name) != 0;
  }
  const auto from_ns = static_cast<std::int64_t>(o.from_s * 1e9);
  const auto to_ns = o.to_s < 0 ? INT64_MAX : static_cast<std::int64_t>(o.to_s * 1e9);
  for (const Sample& s : all) {
    PlayedTopic& t = rec.topics[static_cast<size_t>(s.topic)];
    if (!t.selected) {
      ++rec.filtered;
    } else if (s.source_time_ns < from_ns || s.source_time_ns > to_ns) {
      ++rec.outside_window;
    } else {
      ++t.in_window;
      t.max_bytes = std::max(t.max_bytes, s.size);
      rec.samples.push_back(s);
    }
  }
  // By simulated time; equal times keep the file order.
  std::stable_sort(rec.samples.begin(), rec.samples.end(),
                   [](const Sample& a, const Sample& b) { return a.source_time_ns < b.source_time_ns; });
  return true;
}

// The live system's QoS for the topic (dds/topics.hpp); at --rate 0 every topic keeps every
// sample until each reader has it (KEEP_ALL, the writer blocks), the node state included.
fdds::DataWriterQos qos_for(const std::string& topic, double rate) {
  const dds::Delivery d = topic == dds::topics::kNodeState ? dds::Delivery::kState : dds::Delivery::kEverySample;
  fdds::DataWriterQos q = dds::writer_qos(d);
  if (rate == 0.0) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 8192;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = 8192;
    q.reliability().max_blocking_time = dds::to_duration(1s);
  }
  return q;
}

}  // namespace

std::string rate_text(double rate) {
  if (rate == 0.0) return "0 (as fast as the readers take them)";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", rate);
  return buf;
}

namespace {

class Progress {
 public:
  Progress(bool quiet, std::ostream& err) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), err_(err) {}
  void show(std::int64_t sim_ns, std::int64_t end_ns, double rate, int pass, bool force = false) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < (tty_ ? 200ms : 1s)) return;
    last_ = now;
    char buf[160];
    std::snprintf(buf, sizeof buf, "  sim %7.3f / %.3f s  rate %s%s", static_cast<double>(sim_ns) * 1e-9,
                  static_cast<double>(end_ns) * 1e-9, rate_text(rate).c_str(),
                  pass > 1 ? ("  pass " + std::to_string(pass)).c_str() : "");
    err_ << (tty_ ? "\r" : "") << buf << (tty_ ? "" : "\n") << std::flush;
    shown_ = true;
  }
  void finish() {
    if (shown_ && tty_) err_ << "\n";
    shown_ = false;
  }

 private:
  bool quiet_, tty_, shown_ = false;
  std::ostream& err_;
  Clock::time_point last_{};
};


// The play's DDS side: one pass-through writer per selected topic (in rec.topics) and the clock.
struct Writers {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Writer<msg::ClockPubSubType>> clock;
};

bool open_writers(const ReplayOptions& o, std::uint32_t domain, Recording& rec, Writers& w, std::ostream& err) {
  try {
    std::optional<dds::SecurityFiles> security;
    if (!o.security_dir.empty()) security = dds::security_files(o.security_dir, "replay");
    w.participant = std::make_unique<dds::Participant>(domain, "replay", std::chrono::nanoseconds::zero(), security);
    // One registered type per type name, sized for its largest sample.
    std::map<std::string, std::uint32_t> type_bytes;
    for (const PlayedTopic& t : rec.topics) {
      if (t.selected) type_bytes[t.type] = std::max(type_bytes[t.type], t.max_bytes);
    }
    std::map<std::string, fdds::TypeSupport> types;
    for (const auto& [name, bytes] : type_bytes) types.emplace(name, dds::raw_type(name, bytes));
    for (PlayedTopic& t : rec.topics) {
      if (t.selected) t.writer = std::make_unique<dds::RawWriter>(*w.participant, t.name, types.at(t.type), qos_for(t.name, o.rate));
    }
    w.clock = std::make_unique<dds::Writer<msg::ClockPubSubType>>(*w.participant, dds::topics::kClock, dds::Delivery::kLatest);
    return true;
  } catch (const std::exception& e) {
    err << "hil replay: " << e.what() << "\n";
    return false;
  }
}

void close_writers(Recording& rec, Writers& w) {
  for (PlayedTopic& t : rec.topics) t.writer.reset();
  w.clock.reset();
}

// Samples written before a reader has matched would be lost to it: wait (a few seconds at
// most) until every topic has a reader, then say who listens.
void wait_for_readers(const ReplayOptions& o, const Recording& rec, std::uint32_t domain, const std::atomic<bool>& stop,
                      std::ostream& err) {
  const auto discovery_end = Clock::now() + kDiscoveryWait;
  while (!stop && Clock::now() < discovery_end) {
    bool all = true;
    for (const PlayedTopic& t : rec.topics) all = all && (t.writer == nullptr || t.writer->matched_readers() > 0);
    if (all) break;
    std::this_thread::sleep_for(10ms);
  }
  if (o.quiet) return;
  err << "hil replay: playing " << rec.path << " on DDS domain " << domain << " (" << rec.samples.size()
      << " samples); readers matched:";
  for (const PlayedTopic& t : rec.topics) {
    if (t.writer != nullptr) err << " " << t.name << " " << t.writer->matched_readers() << ";";
  }
  err << "\n";
}

// The samples in simulated-time order, each batch of one time after its clock sample, paced
// by --rate; again with --loop until stopped.
void play_passes(const ReplayOptions& o, Recording& rec, dds::Writer<msg::ClockPubSubType>& clock, const std::atomic<bool>& stop,
                 PlayResult& p, std::ostream& err) {
  p.begin_ns = rec.samples.empty() ? 0 : std::max(rec.samples.front().source_time_ns, static_cast<std::int64_t>(o.from_s * 1e9));
  p.end_ns = rec.samples.empty() ? p.begin_ns : rec.samples.back().source_time_ns;
  p.sim_ns = p.begin_ns;
  msg::Clock tick;
  tick.rate(o.rate);
  auto publish_clock = [&](std::int64_t sim_ns, bool playing) {
    tick.sim_time_ns(static_cast<std::uint64_t>(sim_ns));
    tick.playing(playing);
    clock.write(tick);
    tick.seq(tick.seq() + 1);
  };
  Progress progress(o.quiet, err);
  do {
    ++p.passes;
    const auto pass_start = Clock::now();
    // When simulated time `t` is due on the wall clock at this pass' pace.
    auto pace = [&](std::int64_t t) {
      if (o.rate == 0.0) return;
      const auto due =
          pass_start + std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(t - p.begin_ns) / o.rate));
      while (!stop && Clock::now() < due) std::this_thread::sleep_until(std::min(due, Clock::now() + 100ms));
    };
    std::int64_t next_tick = p.begin_ns;
    for (std::size_t i = 0; i < rec.samples.size() && !stop;) {
      const std::int64_t t = rec.samples[i].source_time_ns;
      for (; next_tick < t && !stop; next_tick += kClockPeriodNs) {
        pace(next_tick);
        publish_clock(next_tick, true);
      }
      pace(t);
      if (stop) break;
      publish_clock(t, true);  // the batch's time, then its samples
      next_tick = t + kClockPeriodNs;
      p.sim_ns = t;
      for (; i < rec.samples.size() && rec.samples[i].source_time_ns == t; ++i) {
        const Sample& s = rec.samples[i];
        PlayedTopic& topic = rec.topics[static_cast<size_t>(s.topic)];
        const std::uint8_t* bytes = rec.bytes.data() + s.offset;
        dds::ReturnCode rc = topic.writer->write(bytes, s.size);
        // A reader lags and the history is full: --rate 0 waits for it, a paced play counts it.
        while (rc == dds::ReturnCode::RETCODE_TIMEOUT && o.rate == 0.0 && !stop) rc = topic.writer->write(bytes, s.size);
        ++(rc == dds::ReturnCode::RETCODE_OK ? topic.published : topic.failed);
      }
      progress.show(p.sim_ns, p.end_ns, o.rate, p.passes);
    }
    progress.show(p.sim_ns, p.end_ns, o.rate, p.passes, true);
  } while (o.loop && !stop);
  progress.finish();
  publish_clock(p.sim_ns, false);
}

// Every reader gets every sample before the writers go (at --rate 0 that is the point).
void await_acknowledgments(const ReplayOptions& o, Recording& rec, PlayResult& p) {
  p.ack_timeout = o.rate == 0.0 ? 30s : 5s;
  for (PlayedTopic& t : rec.topics) {
    if (t.writer == nullptr) continue;
    t.readers = t.writer->matched_readers();
    if (!t.writer->wait_acknowledged(p.ack_timeout)) p.unacknowledged.push_back(t.name);
  }
}

// What the command prints: the recording's counts beside the play's.
void fill_result(const Recording& rec, PlayResult& p) {
  p.path = rec.path;
  for (const PlayedTopic& t : rec.topics)
    p.topics.push_back({t.name, t.type, t.writer != nullptr, t.readers, t.recorded, t.published, t.failed});
  p.filtered = rec.filtered;
  p.outside_window = rec.outside_window;
  p.no_schema = rec.no_schema;
  p.type_conflict = rec.type_conflict;
  p.read = rec.read;
}

}  // namespace

int play(const ReplayOptions& o, std::uint32_t domain, const std::atomic<bool>& stop, PlayResult& p, std::ostream& err) {
  Recording rec;
  if (!load(o, rec, err)) return 2;
  Writers w;
  int status = 3;
  if (open_writers(o, domain, rec, w, err)) {
    wait_for_readers(o, rec, domain, stop, err);
    const auto wall_start = Clock::now();
    play_passes(o, rec, *w.clock, stop, p, err);
    await_acknowledgments(o, rec, p);
    p.play_s = std::chrono::duration<double>(Clock::now() - wall_start).count();  // what the readers took, not what was queued
    p.interrupted = stop;
    fill_result(rec, p);
    status = 0;
  }
  if (w.participant) close_writers(rec, w);
  return status;
}

}  // namespace hil::replay
