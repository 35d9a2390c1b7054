#include "hil/launch/can_segment.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hil/launch/prepare.hpp"
#include "segment_protocol.hpp"

namespace hil::launch {

namespace {

using Clock = std::chrono::steady_clock;

std::string errno_text() { return std::strerror(errno); }

std::string ip_tool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  throw std::runtime_error("'ip' is missing: install the Debian package iproute2");
}

// Runs `ip args...` inside the namespace `netns_fd`; throws with ip's own message.
void run_ip(int netns_fd, const std::vector<std::string>& args) {
  const std::string ip = ip_tool();
  std::vector<char*> argv{const_cast<char*>(ip.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int err[2];
  if (pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error("pipe: " + errno_text());
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(err[1], STDERR_FILENO);
    dup2(err[1], STDOUT_FILENO);
    if (setns(netns_fd, CLONE_NEWNET) != 0) _exit(126);
    execv(ip.c_str(), argv.data());
    _exit(127);
  }
  close(err[1]);
  std::string said;
  char buf[512];
  ssize_t got = 0;
  while ((got = read(err[0], buf, sizeof buf)) > 0) said.append(buf, static_cast<size_t>(got));
  close(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (pid > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  std::string cmd = "ip";
  for (const auto& a : args) cmd += " " + a;
  while (!said.empty() && said.back() == '\n') said.pop_back();
  throw std::runtime_error("'" + cmd + "' in the run's network namespace failed" + (said.empty() ? "" : ": " + said));
}

// Runs `f` on this thread inside `netns_fd`, then returns it to the namespace it was in.
template <class F>
auto inside(int netns_fd, F f) {
  const int own = open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  if (own < 0 || setns(netns_fd, CLONE_NEWNET) != 0) {
    if (own >= 0) close(own);
    throw std::runtime_error("cannot enter the run's network namespace: " + errno_text());
  }
  auto result = f();
  const bool back = setns(own, CLONE_NEWNET) == 0;
  close(own);
  if (!back) throw std::runtime_error("cannot return from the run's network namespace: " + errno_text());
  return result;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

constexpr const char* kHostVeth = "hil-host";

// A new network namespace, held by the descriptor returned; this thread stays in its own.
int make_netns() {
  const int own = open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  if (own < 0) throw std::runtime_error("cannot open this thread's network namespace: " + errno_text());
  if (unshare(CLONE_NEWNET) != 0) {
    close(own);
    throw std::runtime_error("cannot make the run's network namespace (unshare: " + errno_text() + ")");
  }
  const int made = open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  const bool back = setns(own, CLONE_NEWNET) == 0;
  close(own);
  if (!back) std::abort();  // this thread would stay cut off from the host's network
  if (made < 0) throw std::runtime_error("cannot open the run's network namespace: " + errno_text());
  return made;
}

}  // namespace

RunNetns::RunNetns() {
  fd_ = make_netns();
  try {
    run_ip(fd_, {"link", "set", "lo", "up"});
    run_ip(fd_, {"link", "add", kHostVeth, "type", "veth", "peer", "name", kSandboxVeth});
    run_ip(fd_, {"addr", "add", std::string(kHostAddr) + "/30", "dev", kHostVeth});
    run_ip(fd_, {"link", "set", kHostVeth, "up"});
    run_ip(fd_, {"link", "set", kSandboxVeth, "up"});
  } catch (...) {
    close(fd_);
    throw;
  }
}

RunNetns::~RunNetns() {
  if (fd_ >= 0) close(fd_);
}

int RunNetns::listen_on_host_addr(std::uint16_t& port) const {
  return inside(fd_, [&] {
    const int s = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    inet_pton(AF_INET, kHostAddr, &a.sin_addr);
    socklen_t len = sizeof a;
    if (s < 0 || bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(s, 1) != 0 ||
        getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      const std::string why = errno_text();
      if (s >= 0) close(s);
      throw std::runtime_error("cannot listen on " + std::string(kHostAddr) + " in the run's network namespace: " + why);
    }
    port = ntohs(a.sin_port);
    return s;
  });
}

bool can_make_run_netns() {
  // Tried once, in a child: unshare(CLONE_NEWNET) needs CAP_SYS_ADMIN, which root in a
  // container may lack; the veth pair then needs ip(8).
  static const bool can = [] {
    try {
      ip_tool();
    } catch (const std::exception&) {
      return false;
    }
    const pid_t pid = fork();
    if (pid == 0) _exit(unshare(CLONE_NEWNET) == 0 ? 0 : 1);
    int status = 0;
    return pid > 0 && waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }();
  return can;
}

std::string segment_dds_profile(const std::string& own_addr, bool shm) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    << "<!-- Written by hil for one HIL run whose CAN segment runs in the vcan sandbox: UDPv4 on " << own_addr
    << " only (the run's own network namespace), discovery by unicast to both sides"
    << (shm ? "; shared memory between the host's processes" : "") << ". -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n  <profiles>\n    <transport_descriptors>\n";
  if (shm) {
    x << "      <transport_descriptor><transport_id>hil_shm</transport_id><type>SHM</type>"
         "<maxInitialPeersRange>32</maxInitialPeersRange></transport_descriptor>\n";
  }
  x << "      <transport_descriptor><transport_id>hil_udp</transport_id><type>UDPv4</type>\n"
    << "        <interfaceWhiteList><address>" << own_addr << "</address></interfaceWhiteList>\n"
    << "        <maxInitialPeersRange>32</maxInitialPeersRange></transport_descriptor>\n"
    << "    </transport_descriptors>\n"
    << "    <participant profile_name=\"hil_segment\" is_default_profile=\"true\">\n      <rtps>\n        <userTransports>"
    << (shm ? "<transport_id>hil_shm</transport_id>" : "") << "<transport_id>hil_udp</transport_id></userTransports>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n        <builtin>\n"
    << "          <metatrafficUnicastLocatorList><locator><udpv4><address>" << own_addr
    << "</address></udpv4></locator></metatrafficUnicastLocatorList>\n          <initialPeersList>\n";
  for (const char* peer : {RunNetns::kHostAddr, RunNetns::kSandboxAddr}) {
    x << "            <locator><udpv4><address>" << peer << "</address></udpv4></locator>\n";
  }
  x << "          </initialPeersList>\n        </builtin>\n      </rtps>\n    </participant>\n  </profiles>\n</dds>\n";
  return x.str();
}

CanSegment::CanSegment(const std::string& run_dir, const std::string& can_iface, std::chrono::seconds boot_timeout)
    : run_dir_(run_dir) {
  write_file(run_dir + "/dds-host.xml", segment_dds_profile(RunNetns::kHostAddr, true));
  write_file(run_dir + "/dds-sandbox.xml", segment_dds_profile(RunNetns::kSandboxAddr, false));
  std::uint16_t port = 0;
  const int listener = netns_.listen_on_host_addr(port);
  const std::vector<std::string> args = {
      "--sandbox", "--iface", can_iface, "--veth", RunNetns::kSandboxVeth, "--ip", std::string(RunNetns::kSandboxAddr) + "/30",
      // The run's own duration bounds the run; the sandbox only must not outlive the launcher.
      "--timeout", "604800", "--env", "FASTRTPS_DEFAULT_PROFILES_FILE=" + run_dir + "/dds-sandbox.xml", "--",
      executable_dir() + "/hil-segment-agent", "--connect", std::string(RunNetns::kHostAddr) + ":" + std::to_string(port)};
  try {
    sandbox_ = launch::spawn("sandbox", sandbox_script(), args, run_dir + "/sandbox.log", false, {{}, netns_.fd()});
  } catch (...) {
    close(listener);
    throw;
  }
  const auto deadline = Clock::now() + boot_timeout;
  while (sock_ < 0) {
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, 100) == 1) sock_ = accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    const bool ended = launch::poll(sandbox_);
    if (sock_ >= 0) break;
    if (ended || Clock::now() > deadline) {
      close(listener);
      const std::string why = ended ? "the sandbox " + sandbox_.describe()
                                    : "its agent did not connect within " + std::to_string(boot_timeout.count()) + " s";
      launch::stop(sandbox_, std::chrono::milliseconds(5000));
      throw std::runtime_error("cannot start the CAN segment in the vcan sandbox: " + why + " (see " + run_dir + "/sandbox.log)");
    }
  }
  close(listener);
}

CanSegment::~CanSegment() { shut_down(); }

SpawnOptions CanSegment::host_side() const {
  return {{"FASTRTPS_DEFAULT_PROFILES_FILE=" + run_dir_ + "/dds-host.xml"}, netns_.fd()};
}

void CanSegment::send(const std::string& line) {
  if (sock_ < 0 || agent_gone_) return;
  const std::string l = line + "\n";
  if (::send(sock_, l.data(), l.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(l.size())) agent_gone_ = true;
}

bool CanSegment::receive(std::chrono::milliseconds wait) {
  if (sock_ < 0 || agent_gone_) return false;
  pollfd p{sock_, POLLIN, 0};
  while (::poll(&p, 1, static_cast<int>(wait.count())) == 1) {
    char buf[4096];
    const ssize_t got = recv(sock_, buf, sizeof buf, MSG_DONTWAIT);
    if (got <= 0) {
      agent_gone_ = true;
      return false;
    }
    inbox_.append(buf, static_cast<size_t>(got));
    for (size_t nl; (nl = inbox_.find('\n')) != std::string::npos; inbox_.erase(0, nl + 1)) on_line(inbox_.substr(0, nl));
    wait = std::chrono::milliseconds(0);
  }
  return true;
}

void CanSegment::on_line(const std::string& line) try {
  const auto f = protocol_fields(line);
  if (f.size() >= 3 && f[0] == "spawned") {
    remote_[f[1]] = {std::stoi(f[2]), true, -1, 0, ""};
  } else if (f.size() >= 3 && f[0] == "error") {
    remote_[f[1]].error = f[2];
  } else if (f.size() >= 5 && f[0] == "exited" && remote_[f[1]].pid == std::stoi(f[2])) {
    Remote& r = remote_[f[1]];
    r.running = false;
    r.exit_status = std::stoi(f[3]);
    r.signal = std::stoi(f[4]);
  }
} catch (const std::exception&) {  // not a number where one belongs: said, and left out
  std::cerr << "hil: the vcan sandbox's agent sent a malformed line, ignored: '" << line << "'\n";
}

Child CanSegment::spawn(const std::string& name, const std::string& exe, const std::vector<std::string>& args,
                        const std::string& log_path, bool batch) {
  remote_[name] = Remote{};
  std::string line = "spawn\t" + name + "\t" + log_path + "\t" + (batch ? "batch" : "normal") + "\t" + exe;
  for (const auto& a : args) line += "\t" + a;
  send(line);
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (remote_[name].pid < 0 && remote_[name].error.empty()) {
    if (!receive(std::chrono::milliseconds(100)) || Clock::now() > deadline) {
      throw std::runtime_error("the vcan sandbox's agent did not start " + name + " (see " + run_dir_ + "/sandbox.log)");
    }
  }
  if (!remote_[name].error.empty()) throw std::runtime_error(name + " in the vcan sandbox: " + remote_[name].error);
  Child c;
  c.name = name;
  c.running = true;
  c.in_sandbox = true;
  return c;
}

void CanSegment::signal(const Child& c, int sig) {
  if (c.running) send("signal\t" + c.name + "\t" + std::to_string(sig));
}

bool CanSegment::poll(Child& c) {
  if (!c.running) return true;
  receive(std::chrono::milliseconds(0));
  const Remote& r = remote_[c.name];
  if (agent_gone_ && r.running) {  // the sandbox ended under it
    c.running = false;
    c.signal = SIGKILL;
  } else if (!r.running) {
    c.running = false;
    c.exit_status = r.exit_status;
    c.signal = r.signal;
  }
  return !c.running;
}

void CanSegment::stop(Child& c, std::chrono::milliseconds grace) {
  if (poll(c)) return;
  for (int sig : {SIGTERM, SIGKILL}) {
    signal(c, sig);
    const auto deadline = Clock::now() + (sig == SIGTERM ? grace : std::chrono::milliseconds(5000));
    while (!poll(c) && Clock::now() < deadline) receive(std::chrono::milliseconds(10));
    if (!c.running) return;
  }
}

void CanSegment::shut_down() {
  if (sock_ >= 0) {
    send("quit");
    // The agent stops what still runs (at most 2 s each), then the sandbox halts.
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (!launch::poll(sandbox_) && Clock::now() < deadline) {
      receive(std::chrono::milliseconds(0));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    close(sock_);
    sock_ = -1;
  }
  launch::stop(sandbox_, std::chrono::milliseconds(10000));
}

}  // namespace hil::launch
