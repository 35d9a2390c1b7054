#include "hil/can/memory_can_bus.hpp"

#include <algorithm>
#include <chrono>

namespace hil::can {

std::uint64_t MemoryCanBus::frames_carried() const {
  std::lock_guard lock(mutex_);
  return frames_carried_;
}

std::size_t MemoryCanBus::endpoint_count() const {
  std::lock_guard lock(mutex_);
  return endpoints_.size();
}

void MemoryCanBus::attach(MemoryCanEndpoint* endpoint) {
  std::lock_guard lock(mutex_);
  endpoints_.push_back(endpoint);
}

void MemoryCanBus::detach(MemoryCanEndpoint* endpoint) {
  std::lock_guard lock(mutex_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), endpoint), endpoints_.end());
}

void MemoryCanBus::carry(const MemoryCanEndpoint* sender, Frame frame) {
  // One stamp per frame, taken before the lock (the clock may be a test's, with locks of its own).
  frame.timestamp_us = clock_us_ ? clock_us_() : 0;
  {
    std::lock_guard lock(mutex_);
    ++frames_carried_;
    for (MemoryCanEndpoint* e : endpoints_) {
      const bool own = e == sender;
      if (own && !e->receive_own_) continue;
      frame.own = own;
      if (e->accepts(frame)) e->push(frame);
    }
  }
  arrived_.notify_all();
}

MemoryCanEndpoint::MemoryCanEndpoint(MemoryCanBus& bus, const MemoryCanEndpointOptions& options)
    : bus_(bus), receive_own_(options.receive_own_messages), ring_(std::max<std::size_t>(options.queue_frames, 1)) {
  if (!options.filters.empty()) {
    accept_all_ = false;
    filters_ = options.filters;
  }
  bus_.attach(this);
}

MemoryCanEndpoint::~MemoryCanEndpoint() { bus_.detach(this); }

bool MemoryCanEndpoint::send(const Frame& frame) noexcept {
  if (!sendable(frame)) {
    ++counters_.tx_errors;
    return false;
  }
  ++counters_.tx_frames;
  bus_.carry(this, frame);
  return true;
}

bool MemoryCanEndpoint::await_frame(std::unique_lock<std::mutex>& lock, int timeout_ms) {
  if (count_ > 0 || timeout_ms == 0) return count_ > 0;
  if (bus_.idle_hook_) {
    if (bus_.in_idle_hook_) return false;
    // Single-threaded: let the test run the other nodes, then look once more.
    bus_.in_idle_hook_ = true;
    lock.unlock();
    bus_.idle_hook_(timeout_ms);
    lock.lock();
    bus_.in_idle_hook_ = false;
    return count_ > 0;
  }
  auto ready = [&] { return count_ > 0; };
  if (timeout_ms < 0) {
    bus_.arrived_.wait(lock, ready);
  } else {
    bus_.arrived_.wait_for(lock, std::chrono::milliseconds(timeout_ms), ready);
  }
  return count_ > 0;
}

bool MemoryCanEndpoint::receive(Frame& frame, int timeout_ms) noexcept {
  std::unique_lock lock(bus_.mutex_);
  if (await_frame(lock, timeout_ms) && pop(frame)) return true;
  ++counters_.rx_timeouts;
  return false;
}

bool MemoryCanEndpoint::wait_readable(int timeout_ms) noexcept {
  std::unique_lock lock(bus_.mutex_);
  return await_frame(lock, timeout_ms);
}

bool MemoryCanEndpoint::set_filters(std::span<const Filter> filters) noexcept {
  try {
    std::lock_guard lock(bus_.mutex_);
    filters_.assign(filters.begin(), filters.end());
    accept_all_ = false;  // an empty list receives nothing
    return true;
  } catch (...) {  // std::bad_alloc
    return false;
  }
}

bool MemoryCanEndpoint::clear_filters() noexcept {
  std::lock_guard lock(bus_.mutex_);
  accept_all_ = true;
  return true;
}

std::size_t MemoryCanEndpoint::queued() const {
  std::lock_guard lock(bus_.mutex_);
  return count_;
}

bool MemoryCanEndpoint::accepts(const Frame& frame) const {
  if (accept_all_) return true;
  return std::any_of(filters_.begin(), filters_.end(), [&](const Filter& f) { return filter_accepts(f, frame); });
}

void MemoryCanEndpoint::push(const Frame& frame) {
  if (count_ == ring_.size()) {
    ++counters_.rx_dropped;  // a full socket buffer: the kernel drops the newest
    return;
  }
  ring_[(head_ + count_) % ring_.size()] = frame;
  ++count_;
}

bool MemoryCanEndpoint::pop(Frame& frame) {
  if (count_ == 0) return false;
  frame = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  ++counters_.rx_frames;
  return true;
}

}  // namespace hil::can
