// Network namespaces of a test's own, standing for hosts (named hiltest-<pid>-<name>, removed
// when the test ends; a crashed test's are removed by the next one), and a packet capture on
// an interface inside one. Only the addresses a test assigns inside them are used.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <net/ethernet.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace hil::test {

inline int sh_quiet(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

class Netns {
 public:
  // Whether this machine lets the test make one (root with CAP_SYS_ADMIN, iproute2).
  static bool available() {
    static const bool ok = [] {
      const std::string probe = "hiltest-" + std::to_string(getpid()) + "-probe";
      const bool made = sh_quiet("ip netns add " + probe) == 0;
      if (made) sh_quiet("ip netns del " + probe);
      return made;
    }();
    return ok;
  }

  explicit Netns(const std::string& name) : name_("hiltest-" + std::to_string(getpid()) + "-" + name) {
    remove_stale();
    sh_quiet("ip netns del " + name_);
    ok_ = sh_quiet("ip netns add " + name_) == 0 && sh_quiet("ip -n " + name_ + " link set lo up") == 0;
  }
  ~Netns() { sh_quiet("ip netns del " + name_); }
  Netns(const Netns&) = delete;
  Netns& operator=(const Netns&) = delete;

  bool ok() const { return ok_; }
  const std::string& name() const { return name_; }
  // `cmd` run inside (through sh).
  std::string exec(const std::string& cmd) const { return "ip netns exec " + name_ + " sh -c '" + cmd + "'"; }
  int run(const std::string& cmd) const { return sh_quiet("ip -n " + name_ + " " + cmd); }

 private:
  // Namespaces of test processes that no longer exist.
  static void remove_stale() {
    FILE* p = popen("ip netns list 2>/dev/null", "r");
    if (p == nullptr) return;
    char line[256];
    std::vector<std::string> stale;
    while (std::fgets(line, sizeof line, p) != nullptr) {
      std::string n(line);
      n = n.substr(0, n.find_first_of(" \n"));
      if (n.rfind("hiltest-", 0) != 0) continue;
      const std::string pid = n.substr(8, n.find('-', 8) - 8);
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) stale.push_back(n);
    }
    pclose(p);
    for (const auto& n : stale) sh_quiet("ip netns del " + n);
  }
  std::string name_;
  bool ok_ = false;
};

// Every packet on `iface` inside `ns` (an AF_PACKET socket opened in there by a thread that
// entered it), until stop(): what a person with Wireshark on that link would see.
class PacketCapture {
 public:
  PacketCapture(const Netns& ns, const std::string& iface) {
    std::atomic<int> opened{0};
    thread_ = std::thread([&, path = "/run/netns/" + ns.name(), iface] {
      const int nsfd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (nsfd < 0 || setns(nsfd, CLONE_NEWNET) != 0) {
        opened = -1;
        return;
      }
      ::close(nsfd);
      fd_ = socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_ALL));
      // A run sends thousands of packets a second: a buffer that holds them all (root may
      // exceed rmem_max), so that the capture misses none.
      const int bytes = 256 << 20;
      if (fd_ >= 0) setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes);
      sockaddr_ll a{};
      a.sll_family = AF_PACKET;
      a.sll_protocol = htons(ETH_P_ALL);
      a.sll_ifindex = static_cast<int>(if_nametoindex(iface.c_str()));
      if (fd_ < 0 || a.sll_ifindex == 0 || bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        opened = -1;
        return;
      }
      opened = 1;
      std::vector<char> buf(1 << 16);
      while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, 50) <= 0) continue;
        const ssize_t n = recv(fd_, buf.data(), buf.size(), 0);
        if (n > 0) {
          bytes_.append(buf.data(), static_cast<std::size_t>(n));
          ++packets_;
        }
      }
    });
    while (opened == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ok_ = opened == 1;
  }
  ~PacketCapture() { stop(); }
  bool ok() const { return ok_; }
  // Stops capturing; the bytes of every packet, concatenated.
  const std::string& stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return bytes_;
  }
  long packets() const { return packets_; }

 private:
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool ok_ = false;
  int fd_ = -1;
  std::string bytes_;
  long packets_ = 0;
};

}  // namespace hil::test
