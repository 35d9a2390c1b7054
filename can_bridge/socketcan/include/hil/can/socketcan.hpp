// hil_socketcan: a small non-blocking SocketCAN (CAN_RAW) endpoint for classic CAN frames.
//
// One SocketCan is one raw CAN socket bound to one interface (vcan0, can0, ...). Only the
// constructor throws; send() and receive() never throw and never block longer than asked:
// they return false and count what went wrong (libcanard style), so they are fit for the
// real-time path. Frames a socket sends are not received by that same socket unless
// receive_own_messages is set (then they come back in bus order, RawFrame::own set, with the
// kernel's timestamp of their transmission); every other socket on the interface receives
// them (vcan loops frames back to all sockets on it).
//
// On a kernel without SocketCAN (AF_CAN), run the process inside the vcan sandbox:
//   sandbox/run-in-vcan-sandbox -- COMMAND
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace hil::can {

// A classic CAN 2.0 data frame (no RTR, no CAN FD).
struct RawFrame {
  uint32_t id = 0;            // 29-bit (extended) or 11-bit (standard) identifier, no flag bits
  uint8_t len = 0;            // data length 0..8
  uint8_t data[8] = {};
  bool extended = true;       // 29-bit identifier (DroneCAN uses only these)
  uint64_t timestamp_us = 0;  // receive: kernel receive time, CLOCK_REALTIME in us since the
                              // epoch (as candump -t a logs it); ignored by send()
  bool own = false;           // receive: sent by this very socket, echoed back because of
                              // receive_own_messages (the kernel's MSG_CONFIRM); ignored by send()
};

inline constexpr uint32_t kMaxExtendedId = 0x1FFFFFFFu;
inline constexpr uint32_t kMaxStandardId = 0x7FFu;

// Accept frames with (frame.id & mask) == (id & mask) whose extended flag equals `extended`.
struct Filter {
  uint32_t id = 0;
  uint32_t mask = 0;
  bool extended = true;
};

struct SocketCanOptions {
  std::vector<Filter> filters;        // empty: receive every frame (see set_filters)
  int receive_buffer_bytes = 0;       // SO_RCVBUF; 0 keeps the kernel default
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
};

struct SocketCanCounters {
  uint64_t tx_frames = 0;    // frames handed to the kernel
  uint64_t rx_frames = 0;    // frames returned by receive()
  uint64_t tx_errors = 0;    // send() failures other than a full queue (bad frame, interface down)
  uint64_t rx_errors = 0;    // receive() failures other than a timeout
  uint64_t would_block = 0;  // send() found the transmit queue full (EAGAIN/ENOBUFS): frame dropped
  uint64_t rx_timeouts = 0;  // receive() calls that ended without a frame
  uint64_t rx_ignored = 0;   // received frames skipped: RTR, error or malformed frames
  uint64_t rx_dropped = 0;   // frames the kernel dropped for a full socket buffer (SO_RXQ_OVFL)
};

// Thrown by the constructor only. what() names the interface, the cause and errno.
class SocketCanError : public std::system_error {
 public:
  SocketCanError(std::string interface_name, int errno_value, const std::string& message);
  const std::string& interface_name() const noexcept { return interface_name_; }
  int errno_value() const noexcept { return code().value(); }

 private:
  std::string interface_name_;
};

// True when this kernel lets us create a raw CAN socket (AF_CAN and CAN_RAW present).
bool socketcan_available() noexcept;

class SocketCan {
 public:
  // Opens a non-blocking raw CAN socket bound to `interface_name`. Throws SocketCanError when
  // the kernel has no SocketCAN, the interface does not exist, is not CAN, or is down.
  explicit SocketCan(std::string_view interface_name, const SocketCanOptions& options = {});
  ~SocketCan();
  SocketCan(SocketCan&& other) noexcept;
  SocketCan& operator=(SocketCan&& other) noexcept;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  // Queues one frame without blocking. False (and counted) when the frame is invalid
  // (len > 8, id out of range), the queue is full (would_block) or the interface failed.
  bool send(const RawFrame& frame) noexcept;

  // Waits up to timeout_ms (0: poll once; < 0: no limit) for one frame. False on timeout
  // (rx_timeouts) or error (rx_errors); `frame` is only written on success.
  bool receive(RawFrame& frame, int timeout_ms) noexcept;

  // Replaces the receive filters; an empty list receives nothing (kernel semantics). Returns
  // false (errno in last_errno()) when the kernel refuses them.
  bool set_filters(std::span<const Filter> filters) noexcept;
  // Receive every frame again.
  bool clear_filters() noexcept;

  const SocketCanCounters& counters() const noexcept { return counters_; }
  uint64_t tx_errors() const noexcept { return counters_.tx_errors; }
  uint64_t rx_errors() const noexcept { return counters_.rx_errors; }
  uint64_t would_block() const noexcept { return counters_.would_block; }
  int last_errno() const noexcept { return last_errno_; }  // errno of the last failure

  const std::string& interface_name() const noexcept { return interface_name_; }
  int interface_index() const noexcept { return ifindex_; }
  int fd() const noexcept { return fd_; }  // for an external poll()/epoll loop (POLLIN)

 private:
  void close_fd() noexcept;

  int fd_ = -1;
  int ifindex_ = 0;
  int last_errno_ = 0;
  uint32_t last_drop_count_ = 0;
  std::string interface_name_;
  SocketCanCounters counters_;
};

// cansend/candump notation: "12345678#DEADBEEF" (extended ids as 8 hex digits, standard as 3).
std::string format_frame(const RawFrame& frame);

}  // namespace hil::can
