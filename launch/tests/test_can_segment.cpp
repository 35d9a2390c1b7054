// The CAN segment's pieces on this host, in milliseconds: the agent's protocol (the header of
// can_segment.hpp and segment_agent.cpp state it) spoken by the test over loopback TCP, the
// run's network namespace, and the DDS profiles. The sandbox itself is the HIL tests' part.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "../../tests/required.hpp"
#include "../../tests/scratch_dir.hpp"
#include "hil/launch/can_segment.hpp"

namespace fs = std::filesystem;
using namespace hil::launch;

namespace {

// The launcher's side of the agent's connection, on 127.0.0.1.
class FakeLauncher {
 public:
  FakeLauncher() {
    listener_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);  // not inherited by the agent's children
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    listen(listener_, 1);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~FakeLauncher() {
    if (sock_ >= 0) close(sock_);
    close(listener_);
  }
  std::uint16_t port() const { return port_; }
  void accept_agent() { sock_ = accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC); }
  void send(const std::string& line) {
    const std::string l = line + "\n";
    ::send(sock_, l.data(), l.size(), MSG_NOSIGNAL);
  }
  // The next line the agent sent, or "" after 5 s.
  std::string line() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (inbox_.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      pollfd p{sock_, POLLIN, 0};
      if (::poll(&p, 1, 50) != 1) continue;
      char buf[1024];
      const ssize_t got = recv(sock_, buf, sizeof buf, 0);
      if (got <= 0) break;
      inbox_.append(buf, static_cast<size_t>(got));
    }
    const size_t nl = inbox_.find('\n');
    if (nl == std::string::npos) return "";
    const std::string l = inbox_.substr(0, nl);
    inbox_.erase(0, nl + 1);
    return l;
  }
  void close_connection() {
    close(sock_);
    sock_ = -1;
  }

 private:
  int listener_ = -1, sock_ = -1;
  std::uint16_t port_ = 0;
  std::string inbox_;
};

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string x; std::getline(in, x, '\t');) f.push_back(x);
  return f;
}

fs::path scratch(const char* name) {
  const fs::path d = hil::test::scratch_dir("hil-segment-test") / name;
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(SegmentAgent, StartsSignalsAndReportsHowEachProcessEnded) {
  const fs::path dir = scratch("agent");
  FakeLauncher launcher;
  std::ostringstream agent_log;
  int agent_status = -1;
  std::thread agent([&] { agent_status = run_segment_agent("127.0.0.1", launcher.port(), agent_log); });
  launcher.accept_agent();

  launcher.send("spawn\tthree\t" + (dir / "three.log").string() +
                "\tbatch\t/bin/sh\t-c\techo said >&2; awk '{print \"policy \" $41}' /proc/self/stat >&2; exit 3");
  auto f = fields(launcher.line());
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], "spawned");
  EXPECT_EQ(f[1], "three");
  const std::string pid = f[2];
  f = fields(launcher.line());
  EXPECT_EQ(f, (std::vector<std::string>{"exited", "three", pid, "3", "0"}));

  launcher.send("spawn\tsleeper\t" + (dir / "sleeper.log").string() + "\tnormal\t/bin/sleep\t60");
  f = fields(launcher.line());
  ASSERT_EQ(f.at(0), "spawned");
  launcher.send("signal\tsleeper\t" + std::to_string(SIGKILL));
  EXPECT_EQ(fields(launcher.line()), (std::vector<std::string>{"exited", "sleeper", f[2], "-1", "9"}));

  launcher.send("spawn\tbad\t/nonexistent-dir/bad.log\tnormal\t/bin/true");
  f = fields(launcher.line());
  ASSERT_EQ(f.at(0), "error") << agent_log.str();
  EXPECT_NE(f.at(2).find("/nonexistent-dir/bad.log"), std::string::npos) << f.at(2);
  launcher.send("spawn\todd\t" + (dir / "odd.log").string() + "\tfast\t/bin/true");
  f = fields(launcher.line());
  ASSERT_EQ(f.at(0), "error");
  EXPECT_NE(f.at(2).find("scheduling 'fast'"), std::string::npos) << f.at(2);

  launcher.send("spawn\tlast\t" + (dir / "last.log").string() + "\tbatch\t/bin/sleep\t60");
  f = fields(launcher.line());
  ASSERT_EQ(f.at(0), "spawned");
  launcher.send("quit");  // the agent stops what still runs
  EXPECT_EQ(fields(launcher.line()), (std::vector<std::string>{"exited", "last", f[2], "-1", std::to_string(SIGTERM)}));
  agent.join();
  EXPECT_EQ(agent_status, 0);
  std::ifstream said(dir / "three.log");
  std::string text;
  std::getline(said, text);
  EXPECT_EQ(text, "said");
  std::getline(said, text);
  EXPECT_EQ(text, "policy 3");  // SCHED_BATCH, asked for by `batch`: field 41 of /proc/PID/stat
}

// An agent connected to `launcher`, which had it spawn "sleeper" (/bin/sleep 60); the
// agent's reply fields ("spawned", "sleeper", PID).
std::vector<std::string> agent_with_sleeper(FakeLauncher& launcher, const fs::path& dir, std::ostringstream& agent_log,
                                            std::thread& agent) {
  agent = std::thread([&] { run_segment_agent("127.0.0.1", launcher.port(), agent_log); });
  launcher.accept_agent();
  launcher.send("spawn\tsleeper\t" + (dir / "sleeper.log").string() + "\tnormal\t/bin/sleep\t60");
  return fields(launcher.line());
}

TEST(SegmentAgent, AGoneLauncherStopsEverything) {
  FakeLauncher launcher;
  std::ostringstream agent_log;
  std::thread agent;
  const auto f = agent_with_sleeper(launcher, scratch("gone"), agent_log, agent);
  ASSERT_EQ(f.at(0), "spawned");
  launcher.close_connection();
  agent.join();
  EXPECT_NE(agent_log.str().find("the launcher went away"), std::string::npos) << agent_log.str();
  EXPECT_NE(kill(std::stoi(f[2]), 0), 0) << "the process must not outlive the agent's launcher";
}

TEST(SegmentAgent, MalformedMessagesAreLoggedAndIgnored) {
  FakeLauncher launcher;
  std::ostringstream agent_log;
  std::thread agent;
  const auto f = agent_with_sleeper(launcher, scratch("malformed"), agent_log, agent);
  ASSERT_EQ(f.at(0), "spawned");
  launcher.send("");
  launcher.send("signal\tsleeper\tnine");
  launcher.send("explode");
  launcher.send("signal\tsleeper\t9");  // still heard
  EXPECT_EQ(fields(launcher.line()), (std::vector<std::string>{"exited", "sleeper", f[2], "-1", "9"}));
  launcher.send("quit");
  agent.join();
  const std::string said = agent_log.str();
  for (const char* line : {"''", "'signal\tsleeper\tnine'", "'explode'"})
    EXPECT_NE(said.find(std::string("ignored a message it does not know: ") + line), std::string::npos) << said;
}

TEST(SegmentAgent, NoLauncherIsAnErrorThatNamesTheAddress) {
  std::ostringstream log;
  EXPECT_EQ(run_segment_agent("not-an-address", 1, log), 2);
  EXPECT_NE(log.str().find("'not-an-address' is not an IPv4 address"), std::string::npos) << log.str();
}

// The namespace has the veth pair with the host address, and nothing of it shows in ours.
TEST(RunNetns, HoldsTheVethPairAndStaysApartFromTheHost) {
  if (!can_make_run_netns()) HIL_SKIP_UNLESS_REQUIRED("HIL_NETNS_REQUIRED", "needs root or CAP_NET_ADMIN");
  const fs::path dir = scratch("netns");
  {
    RunNetns ns;
    Child c = spawn("ip", "/usr/sbin/ip", {"-o", "addr", "show"}, (dir / "ip.log").string(), false, {{}, ns.fd()});
    while (!poll(c)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(c.exit_status, 0);
    std::ifstream in(dir / "ip.log");
    const std::string inside((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(inside.find(std::string("inet ") + RunNetns::kHostAddr + "/30"), std::string::npos) << inside;
    EXPECT_NE(inside.find("hil-host"), std::string::npos) << inside;
    EXPECT_FALSE(fs::exists("/sys/class/net/hil-host")) << "the veth pair must not be in the host's namespace";
    std::uint16_t port = 0;
    const int s = ns.listen_on_host_addr(port);
    EXPECT_GE(s, 0);
    EXPECT_GT(port, 0);
    close(s);
    // This thread is back in its own namespace: 10.200.0.1 is not an address here.
    const int probe = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    inet_pton(AF_INET, RunNetns::kHostAddr, &a.sin_addr);
    EXPECT_NE(bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    close(probe);
  }
}

TEST(SegmentProfile, EachSideSpeaksOnlyOnItsOwnAddressAndFindsTheOther) {
  const std::string host = segment_dds_profile(RunNetns::kHostAddr, true);
  const std::string uml = segment_dds_profile(RunNetns::kSandboxAddr, false);
  EXPECT_NE(host.find("<interfaceWhiteList><address>10.200.0.1</address></interfaceWhiteList>"), std::string::npos) << host;
  EXPECT_NE(uml.find("<interfaceWhiteList><address>10.200.0.2</address></interfaceWhiteList>"), std::string::npos) << uml;
  EXPECT_NE(host.find("<type>SHM</type>"), std::string::npos);
  EXPECT_EQ(uml.find("SHM"), std::string::npos) << "the sandbox's /dev/shm is its own";
  for (const std::string* p : {&host, &uml}) {
    EXPECT_NE(p->find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
    EXPECT_NE(
        p->find(
            "<locator><udpv4><address>10.200.0.1</address></udpv4></locator>\n            <locator><udpv4><address>10.200.0.2"),
        std::string::npos)
        << *p;
  }
}
