// The agent of the CAN segment, inside the vcan sandbox (can_segment.hpp). One text line per
// message, fields separated by tabs. From the launcher: `spawn NAME LOG SCHED EXE ARG...`
// (SCHED: `batch` or `normal`, the child's scheduling policy, session.hpp's Placement),
// `signal NAME SIGNUM`, `quit`. To it: `spawned NAME PID`, `error NAME WHY`,
// `exited NAME PID STATUS SIGNAL`.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <ostream>
#include <thread>

#include "hil/launch/can_segment.hpp"
#include "segment_protocol.hpp"

namespace hil::launch {

namespace {

// Connects to host:port, retrying for 30 s (the sandbox's network comes up as it boots).
int connect_to(const std::string& host, std::uint16_t port, std::ostream& log) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    log << "hil-segment-agent: error: '" << host << "' is not an IPv4 address\n";
    return -1;
  }
  for (int attempt = 0; attempt < 300; ++attempt) {
    const int s = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (s >= 0 && connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return s;
    if (s >= 0) close(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  log << "hil-segment-agent: error: cannot connect to the launcher at " << host << ":" << port << ": " << std::strerror(errno)
      << "\n";
  return -1;
}

class Agent {
 public:
  explicit Agent(int sock, std::ostream& log) : sock_(sock), log_(log) {}

  int run() {
    bool quit = false;
    while (!quit) {
      pollfd p{sock_, POLLIN, 0};
      // 50 ms: the launcher's requests wake it at once; only the report of a child that
      // ended waits that long (in the sandbox each idle wake-up costs CPU the bus needs).
      if (::poll(&p, 1, 50) == 1) {
        char buf[4096];
        const ssize_t got = recv(sock_, buf, sizeof buf, 0);
        if (got <= 0) {
          log_ << "hil-segment-agent: the launcher went away: stopping everything\n";
          break;
        }
        inbox_.append(buf, static_cast<size_t>(got));
        for (size_t nl; !quit && (nl = inbox_.find('\n')) != std::string::npos; inbox_.erase(0, nl + 1)) {
          quit = !on_line(inbox_.substr(0, nl));
        }
      }
      report_exits();
    }
    for (auto& [name, c] : children_) launch::stop(c, std::chrono::milliseconds(2000));
    report_exits();
    close(sock_);
    return 0;
  }

 private:
  // False on `quit`.
  bool on_line(const std::string& line) {
    const std::vector<std::string> f = protocol_fields(line);
    if (f.size() == 1 && f[0] == "quit") return false;
    if (f.size() >= 5 && f[0] == "spawn") {
      try {
        if (f[3] != "batch" && f[3] != "normal") throw std::runtime_error("scheduling '" + f[3] + "': expected batch or normal");
        SpawnOptions where;
        where.batch = f[3] == "batch";
        Child& c = children_[f[1]] = launch::spawn(f[1], f[4], {f.begin() + 5, f.end()}, f[2], false, where);
        reported_[f[1]] = false;
        send("spawned\t" + f[1] + "\t" + std::to_string(c.pid));
      } catch (const std::exception& e) {
        send("error\t" + f[1] + "\t" + e.what());
      }
    } else if (f.size() == 3 && f[0] == "signal" && !f[2].empty() && f[2].size() < 4 &&
               f[2].find_first_not_of("0123456789") == std::string::npos) {
      if (children_.count(f[1]) && children_[f[1]].running) kill(children_[f[1]].pid, std::stoi(f[2]));
    } else {
      log_ << "hil-segment-agent: ignored a message it does not know: '" << line << "'\n";
    }
    return true;
  }

  void report_exits() {
    for (auto& [name, c] : children_) {
      if (!launch::poll(c) || reported_[name]) continue;
      reported_[name] = true;
      send("exited\t" + name + "\t" + std::to_string(c.pid) + "\t" + std::to_string(c.exit_status) + "\t" +
           std::to_string(c.signal));
    }
  }

  void send(const std::string& line) {
    const std::string l = line + "\n";
    if (::send(sock_, l.data(), l.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(l.size())) {
      log_ << "hil-segment-agent: cannot report '" << line << "': " << std::strerror(errno) << "\n";
    }
  }

  int sock_;
  std::ostream& log_;
  std::string inbox_;
  std::map<std::string, Child> children_;
  std::map<std::string, bool> reported_;
};

}  // namespace

int run_segment_agent(const std::string& host, std::uint16_t port, std::ostream& log) {
  const int sock = connect_to(host, port, log);
  if (sock < 0) return 2;
  return Agent(sock, log).run();
}

}  // namespace hil::launch
