#include "hil/plant/motor_wiring.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace hil::plant {

namespace {

// Abstract socket address: sun_path[0] = 0, then the name (not NUL-terminated).
socklen_t make_address(const std::string& name, sockaddr_un& addr) {
  std::memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  const std::size_t len = std::min(name.size(), sizeof addr.sun_path - 1);
  std::memcpy(addr.sun_path + 1, name.data(), len);
  return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + len);
}

// "tcp:ADDR:PORT" as an IPv4 socket address; false when `address` is not one.
bool tcp_address(const std::string& address, sockaddr_in& addr) {
  if (address.rfind("tcp:", 0) != 0) return false;
  const std::size_t colon = address.rfind(':');
  std::memset(&addr, 0, sizeof addr);
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(std::atoi(address.c_str() + colon + 1)));
  return inet_pton(AF_INET, address.substr(4, colon - 4).c_str(), &addr.sin_addr) == 1;
}

// A socket of the wiring bound (server) or connected (client) to `address`; -1 with errno.
int open_wiring(const std::string& address, bool server) {
  sockaddr_in in{};
  sockaddr_un un{};
  const bool tcp = tcp_address(address, in);
  const socklen_t len = tcp ? sizeof in : make_address(address, un);
  const sockaddr* a = tcp ? reinterpret_cast<const sockaddr*>(&in) : reinterpret_cast<const sockaddr*>(&un);
  const int fd = ::socket(tcp ? AF_INET : AF_UNIX, (tcp ? SOCK_STREAM : SOCK_SEQPACKET) | SOCK_CLOEXEC | (server ? SOCK_NONBLOCK : 0), 0);
  if (fd < 0) return -1;
  const int one = 1;
  if (tcp && server) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (tcp && !server) ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // one sample per tick, now
  if (server ? (::bind(fd, a, len) == 0 && ::listen(fd, 64) == 0) : ::connect(fd, a, len) == 0) return fd;
  const int e = errno;
  ::close(fd);
  errno = e;
  return -1;
}

}  // namespace

std::string motor_wiring_address(std::uint32_t dds_domain_id, const std::string& configured) {
  return configured.empty() ? "hil-motor-wiring-" + std::to_string(dds_domain_id) : configured;
}

MotorWiringServer::MotorWiringServer(const std::string& address, int n_rotors) : rotors_(static_cast<std::size_t>(n_rotors)) {
  sockaddr_in unused;
  stream_ = tcp_address(address, unused);
  listen_fd_ = open_wiring(address, true);
  if (listen_fd_ < 0) {
    throw std::system_error(errno, std::generic_category(),
                            "motor wiring: cannot listen on " + (stream_ ? address : "@" + address));
  }
  // Every ESC, and each restart of one: room for all without growing in the loop.
  fds_.reserve(static_cast<std::size_t>(4 * n_rotors + 8));
  rotors_of_slot_.reserve(fds_.capacity());
  partial_of_slot_.reserve(fds_.capacity());
}

MotorWiringServer::~MotorWiringServer() {
  for (int fd : fds_) ::close(fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

int MotorWiringServer::connected_count() const {
  int n = 0;
  for (const Rotor& r : rotors_) n += r.connected ? 1 : 0;
  return n;
}

void MotorWiringServer::close_slot(std::size_t slot) {
  for (std::size_t r = 0; r < rotors_.size(); ++r) {
    if (((rotors_of_slot_[slot] >> r) & 1u) == 0) continue;
    rotors_[r].connected = false;
    rotors_[r].has_sample = false;
    ++rotors_[r].disconnects;
  }
  ::close(fds_[slot]);
  fds_.erase(fds_.begin() + static_cast<std::ptrdiff_t>(slot));
  rotors_of_slot_.erase(rotors_of_slot_.begin() + static_cast<std::ptrdiff_t>(slot));
  partial_of_slot_.erase(partial_of_slot_.begin() + static_cast<std::ptrdiff_t>(slot));
}

void MotorWiringServer::read_connection(std::size_t slot) {
  // A seqpacket record holds whole samples (several from a process of ESCs); a stream fills
  // the slot's partial sample.
  std::array<MotorWiringSample, 2 * MotorWiringSample::kMaxSubsteps> in;
  while (true) {
    Partial& part = partial_of_slot_[slot];
    char* into = stream_ ? reinterpret_cast<char*>(&part.sample) + part.have : reinterpret_cast<char*>(in.data());
    const ssize_t got = ::recv(fds_[slot], into, stream_ ? sizeof(MotorWiringSample) - part.have : sizeof in, MSG_DONTWAIT);
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    if (got <= 0) {  // closed by the ESC (or it died): the motor is unpowered
      close_slot(slot);
      return;
    }
    std::size_t n = 0;
    if (stream_) {
      part.have += static_cast<std::size_t>(got);
      if (part.have < sizeof(MotorWiringSample)) continue;
      in[n++] = part.sample;
      part.have = 0;
    } else if (got % static_cast<ssize_t>(sizeof(MotorWiringSample)) != 0) {
      ++bad_messages_;
      continue;
    } else {
      n = static_cast<std::size_t>(got) / sizeof(MotorWiringSample);
    }
    for (std::size_t k = 0; k < n; ++k) take(slot, in[k]);
  }
}

void MotorWiringServer::take(std::size_t& slot, const MotorWiringSample& s) {
  if (s.magic != MotorWiringSample::kMagic || s.rotor >= rotors_.size() || s.count > MotorWiringSample::kMaxSubsteps) {
    ++bad_messages_;
    return;
  }
  const std::uint32_t bit = 1u << s.rotor;
  if (s.hello) {
    // A rotor's ESC on this connection (the ESCs of one process share one). A restarted ESC
    // whose old connection the kernel has not closed yet replaces it (closing shifts the
    // later slots: index, never a reference into the vector).
    for (std::size_t o = 0; o < fds_.size(); ++o) {
      if (o != slot && (rotors_of_slot_[o] & bit) != 0) {
        close_slot(o);
        if (o < slot) --slot;
        break;
      }
    }
    rotors_of_slot_[slot] |= bit;
    Rotor& rot = rotors_[s.rotor];
    rot.connected = true;
    rot.has_sample = false;
    ++rot.connects;
    return;
  }
  if ((rotors_of_slot_[slot] & bit) == 0) {  // a sample before its hello, or another connection's rotor
    ++bad_messages_;
    return;
  }
  Rotor& rot = rotors_[s.rotor];
  rot.last = s;
  rot.has_sample = true;
  ++rot.samples;
}

bool MotorWiringServer::poll(int timeout_ms) {
  std::array<pollfd, 64> p{};
  const std::size_t n = std::min(fds_.size(), p.size() - 1);
  p[0] = {listen_fd_, POLLIN, 0};
  for (std::size_t i = 0; i < n; ++i) p[i + 1] = {fds_[i], POLLIN, 0};
  const int ready = ::poll(p.data(), static_cast<nfds_t>(n + 1), timeout_ms);
  if (ready <= 0) return false;
  // Read before accepting, from the last slot down (close_slot shifts the later ones).
  for (std::size_t i = n; i-- > 0;) {
    if (p[i + 1].revents != 0) read_connection(i);
  }
  if (p[0].revents & POLLIN) {
    while (true) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) break;
      if (fds_.size() >= p.size() - 1) {  // more connections than rotors could ever need
        ::close(fd);
        ++bad_messages_;
        continue;
      }
      fds_.push_back(fd);
      rotors_of_slot_.push_back(0);
      partial_of_slot_.push_back({});
      read_connection(fds_.size() - 1);  // the hello is usually there already
    }
  }
  return true;
}

std::uint32_t MotorWiringServer::wait_for(std::uint64_t t_end_us, int timeout_ms, std::uint32_t skip_mask) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    std::uint32_t missing = 0;
    for (std::size_t i = 0; i < rotors_.size(); ++i) {
      const Rotor& r = rotors_[i];
      if (r.connected && !((skip_mask >> i) & 1u) && !(r.has_sample && r.last.t_end_us >= t_end_us)) missing |= 1u << i;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (missing == 0 || left <= 0) return missing;
    poll(static_cast<int>(std::min<long long>(left, 20)));
  }
}

WiredRotors::WiredRotors(int n_rotors, int substeps, double substep_s, double failure_half_life_s)
    : n_(n_rotors),
      substeps_(substeps),
      coast_factor_(std::exp2(-substep_s / (2.0 * failure_half_life_s))),
      speeds_(static_cast<std::size_t>(n_rotors * substeps), 0.0),
      last_radps_(static_cast<std::size_t>(n_rotors), 0.0),
      coasting_(static_cast<std::size_t>(n_rotors), 0) {}

void WiredRotors::reset(int rotor, double speed_radps) {
  last_radps_[static_cast<std::size_t>(rotor)] = speed_radps;
  for (int k = 0; k < substeps_; ++k) speeds_[static_cast<std::size_t>(k * n_ + rotor)] = speed_radps;
}

void WiredRotors::tick(const MotorWiringServer& wiring, std::uint64_t t_end_us, bool lockstep) {
  for (int i = 0; i < n_; ++i) {
    const MotorWiringServer::Rotor& r = wiring.rotor(i);
    const auto ui = static_cast<std::size_t>(i);
    // Substeps of this tick the ESC drove: the last `driven` of them.
    int driven = 0;
    if (r.connected && r.has_sample) {
      driven = lockstep ? (r.last.t_end_us == t_end_us ? std::min<int>(r.last.count, substeps_) : 0) : substeps_;
    }
    coasting_[ui] = driven < substeps_;
    double w = last_radps_[ui];
    for (int k = 0; k < substeps_; ++k) {
      if (k < substeps_ - driven) {
        w *= coast_factor_;
      } else if (lockstep) {
        w = r.last.effective_speed_radps[static_cast<std::size_t>(r.last.count - (substeps_ - k))];
      } else {
        w = r.last.effective_speed_radps[static_cast<std::size_t>(std::max(0, r.last.count - 1))];
      }
      speeds_[static_cast<std::size_t>(k * n_ + i)] = w;
    }
    last_radps_[ui] = w;
  }
}

MotorWiringClient::MotorWiringClient(const std::string& address, int rotor) : MotorWiringClient(address, std::vector<int>{rotor}) {}

MotorWiringClient::MotorWiringClient(const std::string& address, std::vector<int> rotors)
    : address_(address), rotors_(std::move(rotors)) {}

MotorWiringClient::~MotorWiringClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool MotorWiringClient::connect() {
  if (fd_ >= 0) return true;
  fd_ = open_wiring(address_, false);
  if (fd_ < 0) return false;
  queued_ = 0;
  for (int r : rotors_) {
    MotorWiringSample hello;
    hello.rotor = static_cast<std::uint8_t>(r);
    hello.hello = 1;
    queue_[queued_++] = hello;
  }
  return flush();
}

bool MotorWiringClient::send(MotorWiringSample sample) {
  if (fd_ < 0) return false;
  if (rotors_.size() == 1) sample.rotor = static_cast<std::uint8_t>(rotors_.front());
  sample.magic = MotorWiringSample::kMagic;
  if (queued_ == queue_.size()) {
    ++send_failures_;
    return false;
  }
  queue_[queued_++] = sample;
  return rotors_.size() > 1 || flush();  // one ESC: at once; several: at their process' flush()
}

bool MotorWiringClient::flush() {
  if (fd_ < 0 || queued_ == 0) return fd_ >= 0;
  const std::size_t bytes = queued_ * sizeof(MotorWiringSample);
  const std::size_t samples = queued_;
  queued_ = 0;
  const ssize_t sent = ::send(fd_, queue_.data(), bytes, MSG_NOSIGNAL | MSG_DONTWAIT);
  if (sent == static_cast<ssize_t>(bytes)) return true;
  send_failures_ += samples;
  // Plant busy: these samples are lost, counted. (Part of them would break the stream.)
  if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return false;
  ::close(fd_);
  fd_ = -1;
  return false;
}

}  // namespace hil::plant
