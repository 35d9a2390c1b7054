// The ground station node: takes every topic of the run that has a publisher (the wiring
// table says which, node/wiring.hpp), and the lifecycle (hil/node_state), and records each
// sample (its CDR bytes, receive and simulation time) into the run log (logs/FORMAT.md).
// A restarted ground station appends to the same log, which then shows the gap.
#pragma once

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "hil/config/run_config.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/node/node.hpp"

namespace hil::ground_station {

class Channel;   // one recorded topic (ground_station.cpp)
class Arrivals;  // waits until any recorded topic has data

class GroundStationNode final : public node::Node {
 public:
  // Opens (or appends to) RUN/run.hlog and declares one input per topic `wiring` has the
  // ground station take. Throws logs::LogError when the log cannot be opened.
  GroundStationNode(const config::RunConfig& rc, const node::Wiring& wiring, node::Ports& ports, std::ostream& log);
  ~GroundStationNode() override;
  std::string name() const override { return "ground_station"; }
  // Records what arrived; then waits for any topic's data, samples gathering a few ms.
  node::Wake step(node::Clock::time_point now) override;
  bool done() const override { return false; }  // ends only when told (SIGTERM)
  // Records what the inputs still hold and closes the log (with its index).
  void end(node::Clock::time_point now) override;
  void stats(nlohmann::json& j) const override;
  // Recorded as an error event of its own; the recorder goes on (the run decides).
  void intruded(node::Clock::time_point now, const std::string& who) override;

  // Idempotent: end() without a clock (also when the run never got to run).
  void close_log();
  std::uint64_t recorded() const { return recorded_; }
  const std::string& path() const { return path_; }
  // The topics recorded, in the order of their log topic ids.
  std::vector<std::string> topics() const;

 private:
  void drain();

  const std::string path_;
  logs::RunLogWriter writer_;
  std::uint64_t intruders_ = 0;  // findings recorded (intruded)
  std::vector<std::unique_ptr<Channel>> channels_;
  std::unique_ptr<Arrivals> arrivals_;
  std::uint64_t recorded_ = 0;
  bool closed_ = false;
};

// The ground station process: records until `stop` (SIGTERM/SIGINT), then takes what is
// still queued and closes the log with its index. Returns 0, 3 when a publisher of the
// wiring table did not match within the timeout (the log cannot be opened: throws).
int run_ground_station(const node::ProcessContext& context);

}  // namespace hil::ground_station
