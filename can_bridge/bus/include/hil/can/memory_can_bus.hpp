// An in-process CAN bus for tests: several endpoints on one bus, each a CanBus, so the
// bridge logic and the virtual ESCs run together in one process in milliseconds, with the
// semantics of a vcan interface as hil::can::SocketCan sees it:
//  - a frame sent by one endpoint reaches every other endpoint, and itself only with
//    receive_own_messages (Frame::own set); one bus order for all, each frame stamped once
//    with the bus's clock (a supplied function: simulated time in a test);
//  - kernel-like filters (hil/can/can_bus.hpp; no filters given: every frame);
//  - each endpoint's receive queue is bounded (as a socket buffer): a frame that finds it
//    full is counted in rx_dropped, never silently lost.
// Queues are allocated once; send() and receive() neither allocate nor throw.
//
// Waiting: receive() with a timeout on an empty queue calls the bus's idle hook, when one is
// set (a single-threaded test runs the other nodes or advances its clock there, so nothing
// waits on the wall clock), then looks once more; without a hook it waits on a condition
// variable up to timeout_ms (endpoints used from several threads).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <span>
#include <vector>

#include "hil/can/can_bus.hpp"

namespace hil::can {

class MemoryCanEndpoint;

class MemoryCanBus {
 public:
  using ClockUs = std::function<std::uint64_t()>;
  using IdleHook = std::function<void(int timeout_ms)>;

  // clock_us stamps every frame put on the bus (empty: every stamp is 0).
  explicit MemoryCanBus(ClockUs clock_us = {}) : clock_us_(std::move(clock_us)) {}
  MemoryCanBus(const MemoryCanBus&) = delete;
  MemoryCanBus& operator=(const MemoryCanBus&) = delete;

  void set_idle_hook(IdleHook hook) { idle_hook_ = std::move(hook); }
  std::uint64_t frames_carried() const;  // every frame any endpoint sent
  std::size_t endpoint_count() const;

 private:
  friend class MemoryCanEndpoint;
  void attach(MemoryCanEndpoint* endpoint);
  void detach(MemoryCanEndpoint* endpoint);
  void carry(const MemoryCanEndpoint* sender, Frame frame);

  ClockUs clock_us_;
  IdleHook idle_hook_;
  bool in_idle_hook_ = false;  // a receive inside the hook does not call it again
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<MemoryCanEndpoint*> endpoints_;
  std::uint64_t frames_carried_ = 0;
};

struct MemoryCanEndpointOptions {
  std::vector<Filter> filters;        // empty: receive every frame
  bool receive_own_messages = false;  // as CAN_RAW_RECV_OWN_MSGS
  std::size_t queue_frames = 4096;    // receive queue bound (a socket buffer)
};

class MemoryCanEndpoint final : public CanBus {
 public:
  explicit MemoryCanEndpoint(MemoryCanBus& bus, const MemoryCanEndpointOptions& options = {});
  ~MemoryCanEndpoint() override;  // leaves the bus (a node that died)
  MemoryCanEndpoint(const MemoryCanEndpoint&) = delete;
  MemoryCanEndpoint& operator=(const MemoryCanEndpoint&) = delete;

  bool send(const Frame& frame) noexcept override;
  bool receive(Frame& frame, int timeout_ms) noexcept override;
  bool wait_readable(int timeout_ms) noexcept override;
  bool set_filters(std::span<const Filter> filters) noexcept override;
  bool clear_filters() noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::size_t queued() const;

 private:
  friend class MemoryCanBus;
  bool accepts(const Frame& frame) const;  // under the bus's mutex
  void push(const Frame& frame);           // under the bus's mutex
  bool pop(Frame& frame);                  // under the bus's mutex
  // Waits as receive() does (idle hook or condition variable); true when a frame is queued.
  bool await_frame(std::unique_lock<std::mutex>& lock, int timeout_ms);

  MemoryCanBus& bus_;
  bool receive_own_;
  bool accept_all_ = true;
  std::vector<Filter> filters_;
  std::vector<Frame> ring_;  // fixed capacity: queue_frames
  std::size_t head_ = 0, count_ = 0;
  CanBusCounters counters_;
};

}  // namespace hil::can
