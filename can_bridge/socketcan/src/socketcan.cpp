#include "hil/can/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace hil::can {
namespace {

std::string errno_label(int e) {
  const char* name = strerrorname_np(e);
  return "errno " + std::to_string(e) + (name != nullptr ? std::string(" ") + name : std::string());
}

[[noreturn]] void fail(const std::string& iface, int e, const std::string& what) {
  throw SocketCanError(iface, e, "hil::can: cannot open CAN interface '" + iface + "': " + what + " [" + errno_label(e) + "]");
}

std::string sandbox_hint(const std::string& iface) {
  return "run inside the vcan sandbox (sandbox/run-in-vcan-sandbox" + (iface == "vcan0" ? std::string() : " --iface " + iface) +
         " -- COMMAND)";
}

int64_t monotonic_ms() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

std::vector<can_filter> to_kernel(std::span<const Filter> filters) {
  std::vector<can_filter> out;
  out.reserve(filters.size());
  for (const Filter& f : filters) {
    can_filter k{};
    if (f.extended) {
      k.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
      k.can_mask = (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    } else {
      k.can_id = f.id & CAN_SFF_MASK;
      k.can_mask = (f.mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    out.push_back(k);
  }
  return out;
}

// What the kernel tells with a received frame: its receive stamp (CLOCK_REALTIME us; now,
// when it gave none) and its count of frames dropped for a full socket buffer.
struct RxMeta {
  uint64_t stamp_us = 0;
  bool have_drops = false;
  uint32_t drops = 0;
};

uint64_t realtime_us(const timespec& ts) {
  return static_cast<uint64_t>(ts.tv_sec) * 1000000u + static_cast<uint64_t>(ts.tv_nsec) / 1000u;
}

RxMeta read_meta(msghdr& msg) {
  RxMeta m;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      m.stamp_us = realtime_us(ts);
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&m.drops, CMSG_DATA(c), sizeof m.drops);
      m.have_drops = true;
    }
  }
  if (m.stamp_us == 0) {  // no kernel timestamp: take it now
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    m.stamp_us = realtime_us(ts);
  }
  return m;
}

void fill_frame(Frame& frame, const can_frame& cf, uint64_t stamp_us, bool own) {
  const bool ext = (cf.can_id & CAN_EFF_FLAG) != 0;
  frame.id = ext ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & CAN_SFF_MASK);
  frame.extended = ext;
  frame.len = cf.len;
  std::memset(frame.data, 0, sizeof frame.data);
  std::memcpy(frame.data, cf.data, cf.len);
  frame.timestamp_us = stamp_us;
  frame.own = own;
}

}  // namespace

SocketCanError::SocketCanError(std::string interface_name, int errno_value, const std::string& message)
    : std::system_error(errno_value, std::generic_category(), message), interface_name_(std::move(interface_name)) {}

bool socketcan_available() noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

SocketCan::SocketCan(std::string_view interface_name, const SocketCanOptions& options) : interface_name_(interface_name) {
  const std::string& name = interface_name_;
  if (name.empty() || name.size() >= IFNAMSIZ || name.find('/') != std::string::npos) {
    fail(name, EINVAL, "not a valid interface name (1 to " + std::to_string(IFNAMSIZ - 1) + " characters)");
  }

  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT) {
      fail(name, e, "this kernel has no SocketCAN (AF_CAN): " + sandbox_hint(name));
    }
    if (e == EPROTONOSUPPORT) {
      fail(name, e, "this kernel has AF_CAN but no CAN_RAW (module can-raw): 'modprobe can-raw' or " + sandbox_hint(name));
    }
    fail(name, e, "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed");
  }

  // From here on a throw must not leak the socket.
  try {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.data(), name.size());
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
      const int e = errno;
      if (e == ENODEV) {
        fail(name, e,
             "no such interface: create it ('ip link add dev " + name + " type vcan && ip link set up " + name + "') or " +
                 sandbox_hint(name));
      }
      fail(name, e, "SIOCGIFINDEX failed");
    }
    ifindex_ = ifr.ifr_ifindex;

    if (::ioctl(fd_, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
      fail(name, ENODEV, "not a CAN interface (link type " + std::to_string(ifr.ifr_hwaddr.sa_family) + ")");
    }
    if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
      fail(name, ENETDOWN, "the interface is down: 'ip link set up " + name + "'");
    }

    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
      fail(name, errno, "setsockopt(SO_TIMESTAMPNS) failed");
    }
    // Kernel drop counter (best effort: older kernels lack it).
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
    if (options.receive_own_messages && ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) < 0) {
      fail(name, errno, "setsockopt(CAN_RAW_RECV_OWN_MSGS) failed");
    }
    if (options.receive_buffer_bytes > 0 &&
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes, sizeof options.receive_buffer_bytes) < 0) {
      fail(name, errno, "setsockopt(SO_RCVBUF, " + std::to_string(options.receive_buffer_bytes) + ") failed");
    }
    if (!options.filters.empty() && !set_filters(options.filters)) {
      fail(name, last_errno_, "setsockopt(CAN_RAW_FILTER) refused " + std::to_string(options.filters.size()) + " filters");
    }

    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifindex_;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
      fail(name, errno, "bind() failed");
    }
  } catch (...) {
    close_fd();
    throw;
  }
}

SocketCan::~SocketCan() { close_fd(); }

SocketCan::SocketCan(SocketCan&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      ifindex_(other.ifindex_),
      last_errno_(other.last_errno_),
      last_drop_count_(other.last_drop_count_),
      interface_name_(std::move(other.interface_name_)),
      counters_(other.counters_),
      ahead_(other.ahead_),
      ahead_next_(other.ahead_next_),
      ahead_count_(other.ahead_count_) {}

SocketCan& SocketCan::operator=(SocketCan&& other) noexcept {
  if (this != &other) {
    close_fd();
    fd_ = std::exchange(other.fd_, -1);
    ifindex_ = other.ifindex_;
    last_errno_ = other.last_errno_;
    last_drop_count_ = other.last_drop_count_;
    interface_name_ = std::move(other.interface_name_);
    counters_ = other.counters_;
    ahead_ = other.ahead_;
    ahead_next_ = other.ahead_next_;
    ahead_count_ = other.ahead_count_;
  }
  return *this;
}

void SocketCan::close_fd() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

bool SocketCan::send(const Frame& frame) noexcept {
  if (fd_ < 0 || !sendable(frame)) {
    last_errno_ = fd_ < 0 ? EBADF : EINVAL;
    ++counters_.tx_errors;
    return false;
  }
  can_frame cf{};
  cf.can_id = frame.extended ? (frame.id | CAN_EFF_FLAG) : frame.id;
  cf.len = frame.len;
  std::memcpy(cf.data, frame.data, frame.len);
  for (;;) {
    const ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.tx_frames;
      return true;
    }
    if (n < 0 && errno == EINTR) continue;
    last_errno_ = n < 0 ? errno : EIO;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      ++counters_.would_block;
    } else {
      ++counters_.tx_errors;
    }
    return false;
  }
}

int SocketCan::read_ahead() noexcept {
  std::array<can_frame, kReadAhead> cf{};
  std::array<iovec, kReadAhead> iov{};
  struct alignas(cmsghdr) Control {
    char bytes[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
  };
  std::array<Control, kReadAhead> control{};
  std::array<mmsghdr, kReadAhead> msgs{};
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    iov[i] = {&cf[i], sizeof(can_frame)};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = control[i].bytes;
    msgs[i].msg_hdr.msg_controllen = sizeof control[i].bytes;
  }
  const int n = ::recvmmsg(fd_, msgs.data(), kReadAhead, MSG_DONTWAIT, nullptr);
  ahead_next_ = ahead_count_ = 0;
  if (n < 0) return -1;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    const can_frame& f = cf[i];
    if (msgs[i].msg_len != sizeof f || f.len > 8 || (f.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) {
      ++counters_.rx_ignored;
      continue;
    }
    const RxMeta meta = read_meta(msgs[i].msg_hdr);
    if (meta.have_drops) {
      counters_.rx_dropped += static_cast<uint32_t>(meta.drops - last_drop_count_);  // wraps correctly
      last_drop_count_ = meta.drops;
    }
    fill_frame(ahead_[static_cast<std::size_t>(ahead_count_++)], f, meta.stamp_us, (msgs[i].msg_hdr.msg_flags & MSG_CONFIRM) != 0);
  }
  return ahead_count_;
}

bool SocketCan::receive(Frame& frame, int timeout_ms) noexcept {
  if (pending()) {
    frame = ahead_[static_cast<std::size_t>(ahead_next_++)];
    ++counters_.rx_frames;
    return true;
  }
  if (fd_ < 0) {
    last_errno_ = EBADF;
    ++counters_.rx_errors;
    return false;
  }
  // Poll first when a wait is allowed (one syscall fewer when nothing is queued yet: each
  // costs ~40 us in the UML sandbox); poll once more only after EINTR or a skipped frame.
  int64_t deadline_ms = -1;
  bool need_poll = timeout_ms != 0;
  int wait_ms = timeout_ms;
  for (;;) {
    if (need_poll) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, wait_ms);
      if (r == 0) {
        ++counters_.rx_timeouts;
        return false;
      }
      if (r < 0 && errno != EINTR) {
        last_errno_ = errno;
        ++counters_.rx_errors;
        return false;
      }
      // r > 0 (readable, or an error recvmsg will report) or EINTR (recvmsg finds nothing).
    }

    const int got = read_ahead();
    bool retry = false;
    if (got > 0) {
      frame = ahead_[static_cast<std::size_t>(ahead_next_++)];
      ++counters_.rx_frames;
      return true;
    }
    if (got == 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {  // 0: only skipped frames
      retry = true;
    } else {
      last_errno_ = errno;
      ++counters_.rx_errors;
      return false;
    }

    if (!retry) return false;
    if (timeout_ms == 0) {
      ++counters_.rx_timeouts;
      return false;
    }
    if (timeout_ms > 0) {
      const int64_t now = monotonic_ms();
      if (deadline_ms < 0) deadline_ms = now + timeout_ms;  // first re-poll: start the clock
      if (now >= deadline_ms) {
        ++counters_.rx_timeouts;
        return false;
      }
      wait_ms = static_cast<int>(deadline_ms - now);
    }
    need_poll = true;
  }
}

bool SocketCan::wait_readable(int timeout_ms) noexcept {
  if (pending()) return true;
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

bool SocketCan::set_filters(std::span<const Filter> filters) noexcept {
  try {
    const std::vector<can_filter> k = to_kernel(filters);
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.empty() ? nullptr : k.data(),
                     static_cast<socklen_t>(k.size() * sizeof(can_filter))) < 0) {
      last_errno_ = errno;
      return false;
    }
    return true;
  } catch (...) {  // std::bad_alloc
    last_errno_ = ENOMEM;
    return false;
  }
}

bool SocketCan::clear_filters() noexcept {
  const can_filter all{0, 0};  // the kernel default: id & 0 == 0 matches every frame
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &all, sizeof all) < 0) {
    last_errno_ = errno;
    return false;
  }
  return true;
}

}  // namespace hil::can
