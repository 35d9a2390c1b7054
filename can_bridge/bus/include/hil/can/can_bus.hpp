// A CAN bus endpoint as the bridge and the virtual ESCs use it: send one frame, receive one
// frame with a timeout, kernel-like id/mask filters, counters. Implemented by SocketCan (a
// raw SocketCAN socket, hil/can/socketcan.hpp) and by MemoryCanEndpoint (several endpoints
// on one in-process bus, hil/can/memory_can_bus.hpp), so that node logic runs over vcan0 or
// a real can0 in a process and over memory in a unit test, unchanged.
//
// Contract (libcanard-like, fit for the real-time path): send() and receive() never throw
// and never block longer than asked; they return false and count what went wrong. Frames an
// endpoint sends reach every other endpoint on the bus, and itself only with receive own
// messages (then in bus order, Frame::own set, stamped like the others).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "hil/can/frame.hpp"

namespace hil::can {

inline constexpr std::uint32_t kMaxExtendedId = kCanIdMask;
inline constexpr std::uint32_t kMaxStandardId = kStandardCanIdMask;

// Accept frames with (frame.id & mask) == (id & mask) whose extended flag equals `extended`
// (CAN_RAW_FILTER as hil::can::SocketCan sets it: the EFF flag is always compared).
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
};

constexpr bool filter_accepts(const Filter& filter, const Frame& frame) {
  return filter.extended == frame.extended && (frame.id & filter.mask) == (filter.id & filter.mask);
}

struct CanBusCounters {
  std::uint64_t tx_frames = 0;    // frames handed to the bus
  std::uint64_t rx_frames = 0;    // frames returned by receive()
  std::uint64_t tx_errors = 0;    // send() failures other than a full queue (bad frame, interface down)
  std::uint64_t rx_errors = 0;    // receive() failures other than a timeout
  std::uint64_t would_block = 0;  // send() found the transmit queue full: frame dropped
  std::uint64_t rx_timeouts = 0;  // receive() calls that ended without a frame
  std::uint64_t rx_ignored = 0;   // received frames skipped: RTR, error or malformed frames
  std::uint64_t rx_dropped = 0;   // frames dropped for a full receive queue (SO_RXQ_OVFL)
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Queues one frame without blocking. False (and counted) when the frame is invalid
  // (len > 8, id out of range for `extended`), the queue is full (would_block) or the bus failed.
  virtual bool send(const Frame& frame) noexcept = 0;
  // Waits up to timeout_ms (0: poll once; < 0: no limit) for one frame. False on timeout
  // (rx_timeouts) or error (rx_errors); `frame` is only written on success.
  virtual bool receive(Frame& frame, int timeout_ms) noexcept = 0;
  // Waits up to timeout_ms (0: look once; < 0: no limit) until a frame can be received,
  // without taking it: a node's step says what it waits on (node/'s Waitable).
  virtual bool wait_readable(int timeout_ms) noexcept = 0;
  // Replaces the receive filters; an empty list receives nothing (kernel semantics).
  virtual bool set_filters(std::span<const Filter> filters) noexcept = 0;
  // Receive every frame again.
  virtual bool clear_filters() noexcept = 0;
  virtual const CanBusCounters& counters() const noexcept = 0;
};

// A frame's validity for send(): classic CAN, id within its format.
constexpr bool sendable(const Frame& frame) {
  return frame.len <= kFrameMaxDataBytes && frame.id <= (frame.extended ? kMaxExtendedId : kMaxStandardId);
}

// cansend/candump notation: "12345678#DEADBEEF" (extended ids as 8 hex digits, standard as 3).
std::string format_frame(const Frame& frame);

}  // namespace hil::can
