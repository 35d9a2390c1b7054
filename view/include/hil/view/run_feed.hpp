// A run as the view sees it: its run directory's configuration, and its run log followed as
// the ground station writes it (live) or read whole (recorded). poll() reads what the log
// gained since the last call (reopening the file: a reader stops at the end it saw), turns it
// into frames and events (frames.hpp), and notices the end of the run: RUN/summary.json
// (and, for a drill, RUN/report.json) written. Memory is bounded: kMaxFrames frames and
// kMaxEvents events; what is left out is counted (docs/view.md).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"
#include "hil/logs/format.hpp"
#include "hil/view/frames.hpp"

namespace hil::view {

enum class FeedMode { kLive, kRecorded };

class RunFeed {
 public:
  static constexpr std::size_t kMaxFrames = 30000;
  static constexpr std::size_t kMaxEvents = 2000;

  // Reads RUN/config.yaml and its airframe; throws config::ConfigError naming the file.
  RunFeed(const std::string& run_dir, FeedMode mode);
  ~RunFeed();
  RunFeed(const RunFeed&) = delete;
  RunFeed& operator=(const RunFeed&) = delete;

  void poll();
  bool ended() const { return ended_; }

  // The endpoints' bodies (docs/view.md).
  std::string run_json() const;
  std::string status_json() const;
  std::string frames_json(std::uint64_t since, std::size_t max) const { return frames_.page("frames", since, max); }
  std::string events_json(std::uint64_t since) const;
  std::optional<std::string> report_json() const;  // RUN/report.json, once written

 private:
  struct Decoders;  // the topics' PubSub types and their newest samples (run_feed.cpp)

  void read_log();
  void on_data(const std::string& topic, const logs::DataRecord& d);
  void on_event(const logs::EventRecord& e);
  void check_end();

  std::string run_dir_;
  FeedMode mode_;
  config::RunConfig rc_;
  std::string airframe_json_;  // "airframe" and "rotors" of /api/run
  double frame_period_s_;
  std::int64_t frame_period_ns_;
  std::int64_t next_frame_ns_ = 0;

  std::unique_ptr<Decoders> dec_;
  std::vector<std::string> topic_of_;  // by log topic id
  std::uint64_t offset_ = 0;           // where the next unread record starts (0: the first)
  bool log_seen_ = false;
  std::string log_error_;              // the log cannot be read (named in /api/status)
  std::uint64_t damaged_regions_ = 0;  // before intact records (a live log's unwritten tail is not damage)
  std::uint64_t can_bits_ = 0;         // CAN bus time since the last frame (worst case, bits)
  static constexpr std::size_t kCanWindowFrames = 10;
  std::uint64_t can_window_bits_[kCanWindowFrames] = {};  // of the last frames, for the load

  JsonRing frames_{kMaxFrames};
  JsonRing events_{kMaxEvents};
  std::uint64_t event_count_ = 0;
  double sim_time_s_ = 0.0;
  double position_error_m_ = -1.0;  // < 0: no state yet
  std::string controller_mode_;     // "" before the first rotor command
  bool ended_ = false;
  std::string verdict_;
};

}  // namespace hil::view
