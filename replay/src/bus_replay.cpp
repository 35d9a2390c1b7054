// `hil replay RUN --can`: the recorded CAN frames (hil/can_frames) put back on a SocketCAN
// interface in bus order, at the pace of their recorded stamps x --rate (docs/replay.md
// "Bus replay"). Without SocketCAN on this kernel the command runs in the vcan sandbox.
#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <variant>
#include <vector>

#include "CanFramesPubSubTypes.h"
#include "hil/can/socketcan.hpp"
#include "hil/dds/topics.hpp"
#include "hil/launch/prepare.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/run_source.hpp"

namespace hil::replay {

namespace {

namespace fs = std::filesystem;

struct BusRecording {
  std::string path;
  std::vector<can::Frame> frames;  // bus order; timestamp_us as recorded
  std::uint64_t batches = 0, undecodable = 0, outside_window = 0, frames_not_recorded = 0;
  logs::ReadStats read;
};

std::string log_path_of(const std::string& run) {
  std::error_code ec;
  if (fs::is_directory(run, ec)) return (fs::path(run) / "run.hlog").string();
  return run;
}

bool load_frames(const ReplayOptions& o, BusRecording& rec, std::ostream& err) {
  rec.path = log_path_of(o.run);
  logs::RunLogReader reader;
  try {
    reader.open(rec.path);
  } catch (const std::exception& e) {
    err << "hil replay --can: " << e.what() << "\n";
    return false;
  }
  std::vector<std::uint16_t> ids;
  bool topic_seen = false;
  const auto from_ns = static_cast<std::int64_t>(o.from_s * 1e9);
  const auto to_ns = o.to_s < 0 ? INT64_MAX : static_cast<std::int64_t>(o.to_s * 1e9);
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
      rec.frames_not_recorded = std::max(rec.frames_not_recorded, static_cast<std::uint64_t>(batch.frames_not_recorded()));
      if (data->source_time_ns < from_ns || data->source_time_ns > to_ns) {
        rec.outside_window += batch.frames().size();
        continue;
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
  }
  rec.read = reader.stats();
  if (!topic_seen) {
    err << "hil replay --can: " << rec.path << " has no topic " << dds::topics::kCanFrames
        << " (the CAN bridge records it in a HIL run: hil fly --hil)\n";
    return false;
  }
  if (ids.empty()) {
    err << "hil replay --can: topic " << dds::topics::kCanFrames << " in " << rec.path << " is not of type " << type.getName()
        << "\n";
    return false;
  }
  return true;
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

}  // namespace

int bus_replay(const ReplayOptions& o, std::ostream& out, std::ostream& err) {
  if (o.rate < 0.0) {
    err << "hil replay --can: --rate " << o.rate << ": must be >= 0 (0: as fast as the bus takes them)\n";
    return 2;
  }
  if (!o.topics.empty() || o.loop || o.domain >= 0) {
    err << "hil replay --can: --topics, --loop and --domain are for play on DDS; --can sends " << dds::topics::kCanFrames
        << " only, once\n";
    return 2;
  }
  // Bad input is reported before a sandbox boot; the sandboxed command reads the log again.
  BusRecording rec;
  if (!load_frames(o, rec, err)) return 2;
  if (launch::reexec_in_vcan_sandbox(o.argv, o.can_iface)) return 3;

  std::unique_ptr<can::SocketCan> bus;
  try {
    bus = std::make_unique<can::SocketCan>(o.can_iface);
  } catch (const can::SocketCanError& e) {
    err << "hil replay --can: " << e.what() << "\n";
    return 3;
  }
  if (!o.quiet) {
    err << "hil replay --can: sending " << rec.frames.size() << " frames of " << rec.path << " on " << o.can_iface
        << (std::getenv("HIL_SANDBOX") != nullptr ? " (in the user-mode-Linux vcan sandbox)" : "") << "\n";
  }
  std::uint64_t sent = 0, failed = 0;
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  const std::uint64_t first_us = rec.frames.empty() ? 0 : rec.frames.front().timestamp_us;
  for (const can::Frame& f : rec.frames) {
    if (o.rate > 0.0 && f.timestamp_us > first_us) {
      // Absolute deadlines: the pace does not drift with the time the sends take.
      const auto offset_ns = static_cast<std::int64_t>(static_cast<double>(f.timestamp_us - first_us) * 1000.0 / o.rate);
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
    ++(send(*bus, f) ? sent : failed);
  }
  timespec end{};
  clock_gettime(CLOCK_MONOTONIC, &end);
  const double wall_s = static_cast<double>(end.tv_sec - start.tv_sec) + 1e-9 * static_cast<double>(end.tv_nsec - start.tv_nsec);
  const double span_s = rec.frames.empty() ? 0.0 : 1e-6 * static_cast<double>(rec.frames.back().timestamp_us - first_us);

  char rate_buf[32];
  std::snprintf(rate_buf, sizeof rate_buf, "%g", o.rate);
  char buf[200];
  std::snprintf(buf, sizeof buf, "recorded span %.3f s, sent in %.3f s", span_s, wall_s);
  out << "hil replay --can: " << rec.path << " on " << o.can_iface << ": " << sent << " frames sent, " << failed << " failed ("
      << bus->would_block() << " times the transmit queue was full, " << bus->tx_errors() << " errors"
      << (bus->tx_errors() > 0 ? ", last errno " + std::to_string(bus->last_errno()) : "") << "); " << buf << ", rate "
      << (o.rate == 0.0 ? std::string("0 (as fast as the bus takes them)") : std::string(rate_buf)) << "\n";
  out << "  " << rec.batches << " frame batches in the log";
  if (rec.undecodable > 0) out << ", " << rec.undecodable << " undecodable (their frames are not sent)";
  if (rec.outside_window > 0) out << ", " << rec.outside_window << " frames outside --from/--to";
  if (rec.frames_not_recorded > 0) out << "; the bridge could not record " << rec.frames_not_recorded << " frames of the run";
  out << "\n";
  print_log_damage(rec.read, out);
  return failed > 0 ? 3 : 0;
}

}  // namespace hil::replay
