// A node's progress as its launcher follows it: fixed-size records on a pipe meant for them
// (`hil-plant --progress-fd N`), not lines parsed out of the node's log. The framework
// (run_node) writes one every 50 ms of wall time; the launcher shows them and times a drill's
// process faults by their simulated time.
#pragma once

#include <cstdint>
#include <optional>

namespace hil::node {

struct ProgressReport {
  std::uint64_t sim_ns = 0;   // simulated time the node has reached
  std::uint64_t wall_ns = 0;  // wall time since the node started running
};

// The write end. Never blocks: a report the pipe has no room for is dropped and counted
// (the next one says more), as is every report once the reader has gone (the process must
// ignore SIGPIPE for that, as the node processes do: nodes/node_main.hpp).
class ProgressWriter {
 public:
  explicit ProgressWriter(int fd);  // -1: reports go nowhere
  void report(const ProgressReport& r) noexcept;
  std::uint64_t dropped() const { return dropped_; }

 private:
  int fd_;
  std::uint64_t dropped_ = 0;
};

// The read end (non-blocking): takes every whole record the pipe holds.
class ProgressReader {
 public:
  explicit ProgressReader(int fd) : fd_(fd) {}
  // The newest report read so far, after reading what is there now.
  const std::optional<ProgressReport>& poll();

 private:
  int fd_;
  unsigned char partial_[sizeof(ProgressReport)] = {};
  std::size_t have_ = 0;
  std::optional<ProgressReport> latest_;
};

}  // namespace hil::node
