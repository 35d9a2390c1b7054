// A node's declared inputs and outputs (as Drake systems declare ports), typed by the topic
// table (topics.hpp). A port is bound either to DDS (a node process) or to an in-memory bus
// (node logic in unit tests, milliseconds a test): the node's code is the same.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/dds/dds.hpp"

namespace hil::node {

// Something a node can wait on: an input port, a CAN socket.
class Waitable {
 public:
  virtual ~Waitable() = default;
  // True as soon as data is available, false when `timeout` passed without any (an
  // in-memory port never blocks: the test harness owns the clock).
  virtual bool wait(std::chrono::nanoseconds timeout) = 0;
};

// In-process transport: every output writes a copy into the queue of every input of its
// topic. Samples of a kState topic are kept for inputs declared later (TRANSIENT_LOCAL).
class MemoryBus {
 public:
  template <class Msg>
  struct Channel {
    std::vector<std::shared_ptr<std::deque<Msg>>> readers;
    std::vector<Msg> retained;  // kState topics: what a later reader gets first
    int writers = 0;
  };
  template <class Topic>
  Channel<typename Topic::Msg>& channel() {
    auto& slot = channels_[Topic::name];
    if (!slot) slot = std::make_shared<Channel<typename Topic::Msg>>();
    return *std::static_pointer_cast<Channel<typename Topic::Msg>>(slot);
  }
  std::uint64_t writes() const { return writes_; }  // every sample written: the harness' progress
  void count_write() { ++writes_; }

 private:
  std::map<std::string, std::shared_ptr<void>> channels_;
  std::uint64_t writes_ = 0;
};

// What the framework needs of every port, whatever its type.
class PortBase {
 public:
  virtual ~PortBase() = default;
  virtual const char* topic() const = 0;
  virtual bool is_output() const = 0;
  virtual int matched() const = 0;  // readers of an output, writers of an input
};

template <class Topic>
class Input final : public PortBase, public Waitable {
 public:
  using Msg = typename Topic::Msg;
  Input(dds::Participant& p) : dds_(std::make_unique<dds::Reader<typename Topic::PubSub>>(p, Topic::name, Topic::delivery)) {}
  Input(MemoryBus& bus) : bus_(&bus), queue_(std::make_shared<std::deque<Msg>>()) {
    auto& c = bus.channel<Topic>();
    queue_->assign(c.retained.begin(), c.retained.end());
    c.readers.push_back(queue_);
  }
  // Takes the oldest unread sample; false when there is none. Never blocks.
  bool take(Msg& out) noexcept {
    if (dds_) return dds_->take(out);
    if (queue_->empty()) return false;
    out = std::move(queue_->front());
    queue_->pop_front();
    return true;
  }
  // Takes every unread sample, oldest first (tests and replays; a node's step takes one at a time).
  std::vector<Msg> take_all() {
    std::vector<Msg> out;
    Msg m;
    while (take(m)) out.push_back(m);
    return out;
  }
  bool wait(std::chrono::nanoseconds timeout) override { return dds_ ? dds_->wait(timeout) : !queue_->empty(); }
  const char* topic() const override { return Topic::name; }
  bool is_output() const override { return false; }
  int matched() const override { return dds_ ? dds_->matched_writers() : bus_->channel<Topic>().writers; }
  dds::Reader<typename Topic::PubSub>* dds_reader() { return dds_.get(); }  // nullptr in memory

 private:
  std::unique_ptr<dds::Reader<typename Topic::PubSub>> dds_;
  MemoryBus* bus_ = nullptr;
  std::shared_ptr<std::deque<Msg>> queue_;
};

template <class Topic>
class Output final : public PortBase {
 public:
  using Msg = typename Topic::Msg;
  Output(dds::Participant& p) : dds_(std::make_unique<dds::Writer<typename Topic::PubSub>>(p, Topic::name, Topic::delivery)) {}
  Output(MemoryBus& bus) : bus_(&bus) { ++bus.channel<Topic>().writers; }
  // Never throws; false (and counted) when the sample could not be queued.
  bool write(const Msg& m) noexcept {
    if (dds_) return dds_->write(m);
    auto& c = bus_->channel<Topic>();
    for (auto& q : c.readers) q->push_back(m);
    if (Topic::delivery == dds::Delivery::kState) c.retained.push_back(m);
    bus_->count_write();
    ++written_;
    return true;
  }
  // Waits until every matched reader acknowledged every sample (memory: at once).
  bool wait_acknowledged(std::chrono::nanoseconds timeout) { return dds_ ? dds_->wait_acknowledged(timeout) : true; }
  std::uint64_t written() const { return dds_ ? dds_->written() : written_; }
  std::uint64_t failed_writes() const { return dds_ ? dds_->failed_writes() : 0; }
  const char* topic() const override { return Topic::name; }
  bool is_output() const override { return true; }
  int matched() const override {
    return dds_ ? dds_->matched_readers() : static_cast<int>(bus_->channel<Topic>().readers.size());
  }

 private:
  std::unique_ptr<dds::Writer<typename Topic::PubSub>> dds_;
  MemoryBus* bus_ = nullptr;
  std::uint64_t written_ = 0;
};

// The ports of one node, on DDS or on a MemoryBus. Ports live as long as this object.
class Ports {
 public:
  Ports(std::uint32_t domain_id, const std::string& node,
        std::chrono::nanoseconds announcement_period = std::chrono::nanoseconds::zero(),
        const std::optional<dds::SecurityFiles>& security = std::nullopt, dds::Pace pace = dds::Pace::kRealtime)
      : participant_(std::make_unique<dds::Participant>(domain_id, node, announcement_period, security, pace)) {}
  explicit Ports(MemoryBus& bus) : bus_(&bus) {}
  Ports() = default;  // a node outside DDS (a virtual ESC): no ports

  template <class Topic>
  Input<Topic>& input() {
    auto p = participant_ ? std::make_unique<Input<Topic>>(*participant_) : std::make_unique<Input<Topic>>(*bus_);
    Input<Topic>& ref = *p;
    ports_.push_back(std::move(p));
    return ref;
  }
  template <class Topic>
  Output<Topic>& output() {
    auto p = participant_ ? std::make_unique<Output<Topic>>(*participant_) : std::make_unique<Output<Topic>>(*bus_);
    Output<Topic>& ref = *p;
    outputs_.push_back({Topic::name, Topic::delivery, [&ref](std::chrono::nanoseconds t) { return ref.wait_acknowledged(t); },
                        [&ref] {
                          return std::pair{ref.written(), ref.failed_writes()};
                        }});
    ports_.push_back(std::move(p));
    return ref;
  }
  const std::vector<std::unique_ptr<PortBase>>& all() const { return ports_; }
  // The other participants' writers on the domain (nullptr on a MemoryBus).
  const dds::DiscoveredWriters* discovered() const { return participant_ ? &participant_->discovered() : nullptr; }
  // Lets every matched reader receive everything written (at the end of a run).
  void flush(std::chrono::nanoseconds timeout) {
    // One deadline for all, the outputs in turn with short waits: a reader that died without
    // unmatching (until its participant's lease ends) never acknowledges, and must not keep
    // the outputs after it from their live readers, which acknowledge in milliseconds.
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::vector<OutputInfo*> pending;
    for (auto& o : outputs_) pending.push_back(&o);
    while (!pending.empty()) {
      std::erase_if(pending, [](OutputInfo* o) { return o->flush(std::chrono::milliseconds(20)); });
      if (std::chrono::steady_clock::now() >= deadline) break;
    }
  }
  // Samples written per recorded output topic (the run summary compares them with the log).
  nlohmann::json published() const;
  std::uint64_t failed_writes() const;

 private:
  std::unique_ptr<dds::Participant> participant_;
  MemoryBus* bus_ = nullptr;
  std::vector<std::unique_ptr<PortBase>> ports_;
  struct OutputInfo {
    const char* topic;
    dds::Delivery delivery;
    std::function<bool(std::chrono::nanoseconds)> flush;
    std::function<std::pair<std::uint64_t, std::uint64_t>()> written_and_failed;
  };
  std::vector<OutputInfo> outputs_;
};

}  // namespace hil::node
