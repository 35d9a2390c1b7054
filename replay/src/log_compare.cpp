#include "hil/replay/log_compare.hpp"

#include <algorithm>
#include <cstdlib>
#include <cinttypes>
#include <cstdio>
#include <map>

#include "hil/logs/decoders.hpp"
#include "hil/logs/run_log_reader.hpp"

namespace hil::replay {

// Measured on lockstep runs of one configuration (SIL: hil fly tilt-hex --manoeuvre hover
// --duration 2 twice, the 20 s tilt-hex-rotor1 drill and four re-runs; HIL: a 4 s drill and
// two re-runs in the vcan sandbox): every simulation topic is byte-identical; what differs is
// listed here (docs/replay.md "Re-run" has the numbers).
const std::vector<WallClockField> kWallClockFields = {
    {"*", "recv_time_ns", "the recorder's CLOCK_MONOTONIC receive time (not compared at all)"},
    {"hil::msg::CanFrameBatch", "frame<i>_timestamp_us", "the kernel's CLOCK_REALTIME receive stamp of the frame"},
    {"hil::msg::CanFrameBatch", "(frame order, batch boundaries)",
     "which batch a frame lands in and the order of the ESCs' frames within a tick follow the processes' scheduling "
     "(measured, HIL lockstep 4 s drill: 6 of 2001 batches split differently, 407 in another order; every other topic "
     "identical): the frames are compared as the multiset the bus carried, ignoring batches and order"},
    {"hil::msg::CanFrameBatch", "(frames before the first GlobalTimeSync)",
     "the bridge's discovery before the run starts (GetNodeInfo asked again every 200 ms of wall time until each ESC "
     "answered, the NodeStatus of that wait): how many requests an ESC answered depends on when its process started "
     "(measured, HIL 4 s drill re-run: 3 responses of one ESC in one run, 2 in the other); counted, not compared"},
    {"hil::msg::NodeState", "*",
     "lifecycle states are a KEEP_LAST 1 state: which of them the recorder receives depends on when DDS discovery "
     "matched it (the whole topic is not compared; its samples are counted)"},
};

const std::vector<MultiWriterTopic> kMultiWriterTopics = {
    {"hil::msg::RunEvent", "node"},
};

namespace {

struct Sample {
  std::int64_t source_time_ns = 0;
  std::uint32_t seq = 0;
  std::vector<std::uint8_t> bytes;
};

struct Topic {
  std::string name;
  std::string type_name;
  std::vector<Sample> samples;
};

// The writer of a sample on a multi-writer topic ("" on the others, or when it does not decode).
std::string writer_of(const std::string& type_name, std::span<const std::uint8_t> bytes) {
  for (const MultiWriterTopic& m : kMultiWriterTopics) {
    if (type_name != m.type_name) continue;
    const logs::Decoder* decoder = logs::find_decoder(type_name);
    logs::DecodedRow row;
    if (decoder == nullptr || !decoder->decode(bytes, row)) return "";
    const std::vector<std::string> columns = decoder->columns(row.width);
    for (std::size_t c = 0; c < columns.size() && c < row.cells.size(); ++c) {
      if (columns[c] == m.field) return logs::format_cell(row.cells[c]);
    }
  }
  return "";
}

// Topics by name (a multi-writer topic: one per writer), in the order of their first sample. A
// sample recorded twice (same seq, time and bytes as the topic's previous one: the plant
// sends a measurement again when its answer is 100 ms late, in case its reader missed it;
// seen once in a 20 s SIL drill, dozens of times in the sandbox) depends on the processes'
// timing, not on the simulation: skipped and counted.
std::vector<Topic> read_topics(const std::string& path, std::uint64_t& duplicates) {
  logs::RunLogReader reader;
  reader.open(path);
  std::vector<Topic> topics;
  std::map<std::string, std::size_t> by_name;
  std::map<std::uint16_t, std::pair<std::string, std::string>> schemas;  // id -> name, type
  logs::Record r;
  while (reader.next(r)) {
    if (const auto* s = std::get_if<logs::SchemaRecord>(&r.body)) {
      schemas[s->topic_id] = {s->topic_name, s->type_name};
    } else if (const auto* d = std::get_if<logs::DataRecord>(&r.body)) {
      const auto schema = schemas.find(d->topic_id);
      // A topic whose SCHEMA was damaged is still compared, by id.
      std::string name = schema != schemas.end() ? schema->second.first : "<topic " + std::to_string(d->topic_id) + ">";
      const std::string type_name = schema != schemas.end() ? schema->second.second : "";
      if (const std::string writer = writer_of(type_name, d->payload); !writer.empty()) name += "[" + writer + "]";
      auto it = by_name.find(name);
      if (it == by_name.end()) {
        topics.push_back({name, type_name, {}});
        it = by_name.emplace(name, topics.size() - 1).first;
      }
      std::vector<Sample>& samples = topics[it->second].samples;
      if (!samples.empty() && samples.back().seq == d->seq && samples.back().source_time_ns == d->source_time_ns &&
          std::equal(samples.back().bytes.begin(), samples.back().bytes.end(), d->payload.begin(), d->payload.end())) {
        ++duplicates;
        continue;
      }
      samples.push_back({d->source_time_ns, d->seq, {d->payload.begin(), d->payload.end()}});
    }
  }
  return topics;
}

bool matches(const std::string& pattern, const std::string& column) {
  const std::size_t at = pattern.find("<i>");
  if (at == std::string::npos) return pattern == column;
  const std::string before = pattern.substr(0, at);
  const std::string after = pattern.substr(at + 3);
  if (column.size() <= before.size() + after.size()) return false;
  if (column.compare(0, before.size(), before) != 0) return false;
  if (column.compare(column.size() - after.size(), after.size(), after) != 0) return false;
  const std::string middle = column.substr(before.size(), column.size() - before.size() - after.size());
  return middle.find_first_not_of("0123456789") == std::string::npos;
}

// Topics left out as a whole (field "*").
bool is_wall_clock_topic(const std::string& type_name) {
  for (const WallClockField& f : kWallClockFields) {
    if (f.type_name == type_name && std::string(f.field) == "*") return true;
  }
  return false;
}

bool is_wall_clock(const std::string& type_name, const std::string& column) {
  for (const WallClockField& f : kWallClockFields) {
    if (f.type_name == type_name && matches(f.field, column)) return true;
  }
  return false;
}

std::string hex_byte(std::uint8_t b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", b);
  return buf;
}

// The first field in which two samples of one topic differ; nullopt when they agree (in
// every field that is not wall-clock time). `wall_clock` counts the excluded differences.
std::optional<Divergence> compare_samples(const Topic& topic, std::size_t k, const Sample& a, const Sample& b,
                                          std::uint64_t& wall_clock) {
  Divergence d{topic.name, a.source_time_ns, a.seq, k, "", "", ""};
  if (a.source_time_ns != b.source_time_ns) {
    d.field = "source_time_ns";
    d.old_value = std::to_string(a.source_time_ns);
    d.new_value = std::to_string(b.source_time_ns);
    return d;
  }
  if (a.seq != b.seq) {
    d.field = "seq";
    d.old_value = std::to_string(a.seq);
    d.new_value = std::to_string(b.seq);
    return d;
  }
  if (a.bytes == b.bytes) return std::nullopt;
  const logs::Decoder* decoder = logs::find_decoder(topic.type_name);
  logs::DecodedRow ra, rb;
  if (decoder != nullptr && decoder->decode(a.bytes, ra) && decoder->decode(b.bytes, rb)) {
    const std::vector<std::string> columns = decoder->columns(std::max(ra.width, rb.width));
    bool excluded_differs = false;
    const std::size_t n = std::max(ra.cells.size(), rb.cells.size());
    for (std::size_t c = 0; c < n; ++c) {
      const std::string va = c < ra.cells.size() ? logs::format_cell(ra.cells[c]) : "(none)";
      const std::string vb = c < rb.cells.size() ? logs::format_cell(rb.cells[c]) : "(none)";
      if (va == vb) continue;
      const std::string column = c < columns.size() ? columns[c] : "field " + std::to_string(c);
      if (is_wall_clock(topic.type_name, column)) {
        excluded_differs = true;
        continue;
      }
      d.field = column;
      d.old_value = va;
      d.new_value = vb;
      return d;
    }
    if (excluded_differs) {
      ++wall_clock;
      return std::nullopt;
    }
    // Every decoded field agrees, yet the bytes differ (padding?): the byte is the divergence.
  }
  const std::size_t n = std::min(a.bytes.size(), b.bytes.size());
  std::size_t i = 0;
  while (i < n && a.bytes[i] == b.bytes[i]) ++i;
  d.field = "sample byte " + std::to_string(i);
  d.old_value = i < a.bytes.size() ? hex_byte(a.bytes[i]) : "(end, " + std::to_string(a.bytes.size()) + " bytes)";
  d.new_value = i < b.bytes.size() ? hex_byte(b.bytes[i]) : "(end, " + std::to_string(b.bytes.size()) + " bytes)";
  return d;
}

// One CAN frame as compared: everything but the kernel's stamp.
struct FrameKey {
  std::string key;  // "id len data tx extended"
  std::int64_t batch_time_ns = 0;
  std::uint32_t batch_seq = 0;
  std::size_t batch = 0;
  std::size_t index = 0;
};

// A DroneCAN GlobalTimeSync (message, data type id 4): the first one starts the run's bus.
bool is_time_sync(const std::string& id_cell) {
  const std::uint64_t id = std::strtoull(id_cell.c_str(), nullptr, 10);
  return (id & 0x80u) == 0 && ((id >> 8) & 0xFFFFu) == 4u;
}

// The frames of the run, from the first GlobalTimeSync on (all of them when there is none);
// those before it (the bridge's discovery) are counted in `discovery`.
std::vector<FrameKey> frames_of(const Topic& t, std::uint64_t& discovery) {
  std::vector<FrameKey> frames;
  std::size_t first_sync = SIZE_MAX;
  const logs::Decoder* decoder = logs::find_decoder(t.type_name);
  for (std::size_t b = 0; b < t.samples.size(); ++b) {
    logs::DecodedRow row;
    if (decoder == nullptr || !decoder->decode(t.samples[b].bytes, row)) {
      frames.push_back({"undecodable batch", t.samples[b].source_time_ns, t.samples[b].seq, b, 0});
      continue;
    }
    const std::vector<std::string> columns = decoder->columns(row.width);
    for (std::size_t i = 0; i < row.width; ++i) {
      std::string key, id;
      for (const char* f : {"id", "len", "data", "tx", "extended"}) {
        const std::string column = "frame" + std::to_string(i) + "_" + f;
        const auto at = std::find(columns.begin(), columns.end(), column);
        const std::size_t c = static_cast<std::size_t>(at - columns.begin());
        const std::string cell = c < row.cells.size() ? logs::format_cell(row.cells[c]) : "?";
        if (std::string(f) == "id") id = cell;
        key += std::string(key.empty() ? "" : " ") + f + "=" + cell;
      }
      if (first_sync == SIZE_MAX && is_time_sync(id)) first_sync = frames.size();
      frames.push_back({key, t.samples[b].source_time_ns, t.samples[b].seq, b, i});
    }
  }
  if (first_sync != SIZE_MAX) {
    discovery += first_sync;
    frames.erase(frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(first_sync));
  }
  return frames;
}

// The first frame of `from` (in its order) that `other` does not carry as often.
std::optional<FrameKey> first_unmatched(const std::vector<FrameKey>& from, const std::vector<FrameKey>& other) {
  std::map<std::string, std::int64_t> count;
  for (const FrameKey& f : other) ++count[f.key];
  for (const FrameKey& f : from) {
    if (--count[f.key] < 0) return f;
  }
  return std::nullopt;
}

// CAN frames compared as the multiset the bus carried (kWallClockFields says why).
std::optional<Divergence> compare_can_frames(const Topic& a, const Topic& b, LogComparison& result) {
  const std::vector<FrameKey> fa = frames_of(a, result.discovery_frames);
  const std::vector<FrameKey> fb = frames_of(b, result.discovery_frames);
  std::uint64_t& frames_compared = result.can_frames_compared;
  frames_compared += std::min(fa.size(), fb.size());
  const std::optional<FrameKey> lost = first_unmatched(fa, fb);
  const std::optional<FrameKey> added = first_unmatched(fb, fa);
  if (!lost && !added) return std::nullopt;
  const bool report_lost = lost && (!added || lost->batch_time_ns <= added->batch_time_ns);
  const FrameKey& f = report_lost ? *lost : *added;
  const std::string name = "frame" + std::to_string(f.index);
  return Divergence{a.name.empty() ? b.name : a.name,
                    f.batch_time_ns,
                    f.batch_seq,
                    f.batch,
                    name,
                    report_lost ? f.key : "(not on the bus)",
                    report_lost ? "(not on the bus)" : f.key};
}

}  // namespace

LogComparison compare_run_logs(const std::string& old_log, const std::string& new_log) {
  LogComparison result;
  const std::vector<Topic> old_topics = read_topics(old_log, result.old_duplicates);
  const std::vector<Topic> new_topics = read_topics(new_log, result.new_duplicates);
  const Topic kNone;
  std::vector<std::string> names;
  for (const Topic& t : old_topics) names.push_back(t.name);
  for (const Topic& t : new_topics) {
    if (std::find(names.begin(), names.end(), t.name) == names.end()) names.push_back(t.name);
  }
  const auto find = [&](const std::vector<Topic>& ts, const std::string& name) -> const Topic& {
    const auto it = std::find_if(ts.begin(), ts.end(), [&](const Topic& t) { return t.name == name; });
    return it == ts.end() ? kNone : *it;
  };
  for (const std::string& name : names) {
    const Topic& a = find(old_topics, name);
    const Topic& b = find(new_topics, name);
    if (is_wall_clock_topic(a.name.empty() ? b.type_name : a.type_name)) {
      result.excluded_samples += a.samples.size() + b.samples.size();
      result.excluded_topics.push_back(name);
      continue;
    }
    ++result.topics;
    std::optional<Divergence> first;
    const std::size_t n = std::min(a.samples.size(), b.samples.size());
    const Topic& typed = a.name.empty() ? b : a;  // (name and type; a topic may be in one log only)
    if (typed.type_name == "hil::msg::CanFrameBatch") {
      first = compare_can_frames(a, b, result);
      if (first && (!result.first || first->sim_time_ns < result.first->sim_time_ns)) result.first = first;
      continue;
    }
    for (std::size_t k = 0; k < n && !first; ++k) {
      ++result.samples_compared;
      first = compare_samples(typed, k, a.samples[k], b.samples[k], result.wall_clock_differences);
    }
    if (!first && a.samples.size() != b.samples.size()) {
      const Sample& extra = a.samples.size() > n ? a.samples[n] : b.samples[n];
      first = Divergence{name,
                         extra.source_time_ns,
                         extra.seq,
                         n,
                         "samples",
                         std::to_string(a.samples.size()) + " samples",
                         std::to_string(b.samples.size()) + " samples"};
    }
    if (first && (!result.first || first->sim_time_ns < result.first->sim_time_ns)) result.first = first;
  }
  return result;
}

std::string divergence_text(const Divergence& d) {
  char t[64];
  std::snprintf(t, sizeof t, "%.6f", static_cast<double>(d.sim_time_ns) * 1e-9);
  return d.topic + " at t = " + t + " s (seq " + std::to_string(d.seq) + ", sample " + std::to_string(d.sample) +
         "): " + d.field + " " + d.old_value + " (recorded) vs " + d.new_value + " (re-run)";
}

}  // namespace hil::replay
