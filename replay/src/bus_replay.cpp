// Bus replay (hil/replay/bus_replay.hpp): the recorded hil/can_frames read back, and sent on a
// SocketCAN interface at their recorded pace. The command is cli/bus_replay_command.
#include "hil/replay/bus_replay.hpp"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "CanFramesPubSubTypes.h"
#include "hil/dds/topics.hpp"
#include "hil/logs/cdr_payload.hpp"

namespace hil::replay {

namespace {

namespace fs = std::filesystem;

std::string log_path_of(const std::string& run) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) return (fs::path(run) / "run.hlog").string();
  return run;
}

// One recorded batch's frames into `rec`, unless it lies outside the window.
void add_batch(const msg::CanFrameBatch& batch, std::int64_t source_time_ns, std::int64_t from_ns, std::int64_t to_ns,
               BusRecording& rec) {
  rec.frames_not_recorded = std::max(rec.frames_not_recorded, static_cast<std::uint64_t>(batch.frames_not_recorded()));
  if (source_time_ns < from_ns || source_time_ns > to_ns) {
    rec.outside_window += batch.frames().size();
    return;
  }
  for (const msg::CanFrame& f : batch.frames()) {
    can::Frame c;
    c.id = f.id();
    c.extended = f.extended();
    c.len = std::min<std::uint8_t>(f.len(), static_cast<std::uint8_t>(can::kFrameMaxDataBytes));
    std::copy(f.data().begin(), f.data().begin() + c.len, c.data);
    c.timestamp_us = f.timestamp_us();
    rec.frames.push_back(c);
  }
}

// Sends one frame; a full transmit queue is waited out briefly (poll for POLLOUT) before the
// frame counts as failed.
bool send(can::SocketCan& bus, const can::Frame& f) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    const std::uint64_t blocked = bus.would_block();
    if (bus.send(f)) return true;
    if (bus.would_block() == blocked) return false;  // an error, not a full queue
    pollfd p{bus.fd(), POLLOUT, 0};
    poll(&p, 1, 5);
  }
  return false;
}

// Sleeps until `offset_ns` after `start` (CLOCK_MONOTONIC).
void sleep_until(const timespec& start, std::int64_t offset_ns) {
  timespec due = start;
  due.tv_sec += static_cast<time_t>(offset_ns / 1'000'000'000);
  due.tv_nsec += static_cast<long>(offset_ns % 1'000'000'000);
  if (due.tv_nsec >= 1'000'000'000) {
    due.tv_nsec -= 1'000'000'000;
    ++due.tv_sec;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr) == EINTR) {
  }
}

}  // namespace

bool load_bus_recording(const std::string& run, double from_s, double to_s, BusRecording& rec, std::string& error) {
  rec.path = log_path_of(run);
  logs::RunLogReader reader;
  try {
    reader.open(rec.path);
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  std::vector<std::uint16_t> ids;
  bool topic_seen = false;
  const auto from_ns = static_cast<std::int64_t>(from_s * 1e9);
  const auto to_ns = to_s < 0 ? INT64_MAX : static_cast<std::int64_t>(to_s * 1e9);
  msg::CanFrameBatchPubSubType type;
  msg::CanFrameBatch batch;
  logs::Record record;
  while (reader.next(record)) {
    if (const auto* schema = std::get_if<logs::SchemaRecord>(&record.body)) {
      if (schema->topic_name != dds::topics::kCanFrames) continue;
      topic_seen = true;
      if (schema->type_name == type.getName()) ids.push_back(schema->topic_id);
    } else if (const auto* data = std::get_if<logs::DataRecord>(&record.body)) {
      if (std::find(ids.begin(), ids.end(), data->topic_id) == ids.end()) continue;
      ++rec.batches;
      if (!logs::deserialize_sample(type, data->payload, batch)) {
        ++rec.undecodable;
        continue;
      }
      add_batch(batch, data->source_time_ns, from_ns, to_ns, rec);
    }
  }
  rec.read = reader.stats();
  if (!topic_seen) {
    error = rec.path + " has no topic " + std::string(dds::topics::kCanFrames) +
            " (the CAN bridge records it in a HIL run: hil fly --hil)";
    return false;
  }
  if (ids.empty()) {
    error = "topic " + std::string(dds::topics::kCanFrames) + " in " + rec.path + " is not of type " + type.getName();
    return false;
  }
  return true;
}

BusReplayResult send_recorded_frames(can::SocketCan& bus, const std::vector<can::Frame>& frames, double rate) {
  BusReplayResult r;
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  const std::uint64_t first_us = frames.empty() ? 0 : frames.front().timestamp_us;
  for (const can::Frame& f : frames) {
    if (rate > 0.0 && f.timestamp_us > first_us) {
      // Absolute deadlines: the pace does not drift with the time the sends take.
      sleep_until(start, static_cast<std::int64_t>(static_cast<double>(f.timestamp_us - first_us) * 1000.0 / rate));
    }
    ++(send(bus, f) ? r.sent : r.failed);
  }
  timespec end{};
  clock_gettime(CLOCK_MONOTONIC, &end);
  r.wall_s = static_cast<double>(end.tv_sec - start.tv_sec) + 1e-9 * static_cast<double>(end.tv_nsec - start.tv_nsec);
  r.span_s = frames.empty() ? 0.0 : 1e-6 * static_cast<double>(frames.back().timestamp_us - first_us);
  return r;
}

}  // namespace hil::replay
