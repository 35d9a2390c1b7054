// Two run logs compared record by record (the rerun's verdict): the DATA records of each
// topic in file order, sample by sample, field by field through the logs/ decoders. Fields
// that carry wall-clock time cannot repeat and are left out (kWallClockFields, the one list).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hil::replay {

// A field that legitimately differs between two runs of the same lockstep configuration.
struct WallClockField {
  const char* type_name;  // DDS type, or "*" for the record header
  const char* field;      // decoder column; "<i>" stands for a frame/rotor number; "*": the whole topic
  const char* why;
};
extern const std::vector<WallClockField> kWallClockFields;

// Topics every node publishes on: their samples interleave in the order they reached the
// recorder (wall-clock timing), so each writer's samples are compared as a stream of their
// own, "hil/node_state[controller]". `field` is the decoder column naming the writer.
struct MultiWriterTopic {
  const char* type_name;
  const char* field;
};
extern const std::vector<MultiWriterTopic> kMultiWriterTopics;

struct Divergence {
  std::string topic;
  std::int64_t sim_time_ns = 0;  // of the recorded (old) sample, or of the first extra one
  std::uint32_t seq = 0;
  std::uint64_t sample = 0;  // index in the topic, from 0
  std::string field;         // decoder column, "source_time_ns", "seq", "samples" or "sample byte k"
  std::string old_value;
  std::string new_value;
};

struct LogComparison {
  std::uint64_t samples_compared = 0;     // sample pairs looked at
  std::uint64_t can_frames_compared = 0;  // CAN frames (compared as a multiset, not per batch)
  std::uint64_t discovery_frames = 0;     // the bridge's discovery before the run (not compared, both logs)
  std::uint64_t topics = 0;
  std::uint64_t wall_clock_differences = 0;  // excluded fields that did differ (expected)
  std::vector<std::string> excluded_topics;  // left out as a whole (kWallClockFields "*")
  std::uint64_t excluded_samples = 0;        // their samples, both logs
  // Samples recorded twice in a row (same seq, time, bytes): re-sent measurements, not compared.
  std::uint64_t old_duplicates = 0;
  std::uint64_t new_duplicates = 0;
  std::optional<Divergence> first;  // earliest in simulated time; none: identical
};

// Throws logs::LogError naming the file when a log cannot be read.
LogComparison compare_run_logs(const std::string& old_log, const std::string& new_log);

// "hil/vehicle_state at t = 5.012 s (seq 2506): p_W_m_z 1.0002 (recorded) vs 0.9987 (re-run)"
std::string divergence_text(const Divergence& d);

}  // namespace hil::replay
