// hil_socketcan: a small non-blocking SocketCAN (CAN_RAW) endpoint for classic CAN frames.
//
// One SocketCan is one raw CAN socket bound to one interface (vcan0, can0, ...). Only the
// constructor throws; send() and receive() never throw and never block longer than asked:
// they return false and count what went wrong (libcanard style), so they are fit for the
// real-time path. Frames a socket sends are not received by that same socket unless
// receive_own_messages is set (then they come back in bus order, Frame::own set, with the
// kernel's timestamp of their transmission); every other socket on the interface receives
// them (vcan loops frames back to all sockets on it). It is the CanBus (hil/can/can_bus.hpp)
// of a process; tests of node logic use the in-memory bus instead.
//
// On a kernel without SocketCAN (AF_CAN), run the process inside the vcan sandbox:
//   sandbox/run-in-vcan-sandbox -- COMMAND
#pragma once

#include <cstdint>
#include <array>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "hil/can/can_bus.hpp"

namespace hil::can {

struct SocketCanOptions {
  std::vector<Filter> filters;        // empty: receive every frame (see set_filters)
  int receive_buffer_bytes = 0;       // SO_RCVBUF; 0 keeps the kernel default
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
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

class SocketCan final : public CanBus {
 public:
  // Opens a non-blocking raw CAN socket bound to `interface_name`. Throws SocketCanError when
  // the kernel has no SocketCAN, the interface does not exist, is not CAN, or is down.
  explicit SocketCan(std::string_view interface_name, const SocketCanOptions& options = {});
  ~SocketCan() override;
  SocketCan(SocketCan&& other) noexcept;
  SocketCan& operator=(SocketCan&& other) noexcept;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  // CanBus. Failures set last_errno(); the kernel's refusal of filters too.
  bool send(const Frame& frame) noexcept override;
  // Takes the kernel's queue up to kReadAhead frames per system call (recvmmsg) and hands
  // them out one per call: in the vcan sandbox each system call costs ~40 us.
  bool receive(Frame& frame, int timeout_ms) noexcept override;
  bool wait_readable(int timeout_ms) noexcept override;  // frames read ahead, or poll(POLLIN)
  bool set_filters(std::span<const Filter> filters) noexcept override;
  bool clear_filters() noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  uint64_t tx_errors() const noexcept { return counters_.tx_errors; }
  uint64_t rx_errors() const noexcept { return counters_.rx_errors; }
  uint64_t would_block() const noexcept { return counters_.would_block; }
  int last_errno() const noexcept { return last_errno_; }  // errno of the last failure

  const std::string& interface_name() const noexcept { return interface_name_; }
  int interface_index() const noexcept { return ifindex_; }
  // For an external poll()/epoll loop (POLLIN); frames already read ahead (pending()) are
  // not in the kernel's queue any more.
  int fd() const noexcept { return fd_; }
  bool pending() const noexcept { return ahead_next_ < ahead_count_; }

  static constexpr int kReadAhead = 16;

 private:
  void close_fd() noexcept;
  // One recvmmsg(MSG_DONTWAIT) into ahead_: the number of valid frames, or -1 with errno
  // (EAGAIN: nothing queued).
  int read_ahead() noexcept;

  int fd_ = -1;
  int ifindex_ = 0;
  int last_errno_ = 0;
  uint32_t last_drop_count_ = 0;
  std::string interface_name_;
  CanBusCounters counters_;
  std::array<Frame, kReadAhead> ahead_{};
  int ahead_next_ = 0, ahead_count_ = 0;
};

}  // namespace hil::can
