// The motor wiring over real sockets, in one process: connection, samples, an ESC that dies
// (its rotor coasts with the seed 000 Sec. VII decay) and one that restarts; each over the
// abstract Unix socket and over TCP (the vcan sandbox's CAN segment), on 127.0.0.1 here.
#include <gtest/gtest.h>

#include <unistd.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cmath>
#include <map>
#include <thread>
#include <memory>
#include <string>

#include "hil/plant/motor_wiring.hpp"

using namespace hil::plant;

namespace {

// An address of the parameter's kind, the same for the same `what` within the process.
std::string address(const char* what, const std::string& kind) {
  if (kind == "unix") return std::string("hil-test-wiring-") + what + "-" + std::to_string(::getpid());
  static std::map<std::string, int> ports;
  if (!ports.count(what)) {  // a port free now (the kernel's pick), for this test
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
    ::close(s);
    ports[what] = ntohs(a.sin_port);
  }
  return "tcp:127.0.0.1:" + std::to_string(ports[what]);
}

class MotorWiring : public ::testing::TestWithParam<std::string> {
 protected:
  std::string unique_name(const char* what) const { return address(what, GetParam()); }
};

MotorWiringSample sample(std::uint64_t t_end_us, std::initializer_list<double> speeds) {
  MotorWiringSample s;
  s.t_end_us = t_end_us;
  for (double w : speeds) s.effective_speed_radps[s.count++] = w;
  return s;
}

void wait_connected(MotorWiringServer& server, int n) {
  for (int k = 0; k < 200 && server.connected_count() < n; ++k) server.poll(10);
  ASSERT_EQ(server.connected_count(), n);
}

}  // namespace

TEST_P(MotorWiring, SamplesReachTheirRotorAndTheTickUsesTheirSubsteps) {
  MotorWiringServer server(unique_name("samples"), 2);
  MotorWiringClient esc0(unique_name("samples"), 0), esc1(unique_name("samples"), 1);
  ASSERT_TRUE(esc0.connect());
  ASSERT_TRUE(esc1.connect());
  wait_connected(server, 2);

  ASSERT_TRUE(esc0.send(sample(2000, {10, 11, 12, 13})));
  ASSERT_TRUE(esc1.send(sample(2000, {20, 21, 22, 23})));
  EXPECT_EQ(server.wait_for(2000, 1000, 0), 0u);
  WiredRotors rotors(2, 4, 0.0005, 0.1);
  rotors.tick(server, 2000, true);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(rotors.speed_radps(k, 0), 10 + k);
    EXPECT_EQ(rotors.speed_radps(k, 1), 20 + k);
  }
  EXPECT_FALSE(rotors.coasting(0));
  // Nothing for the next tick yet: wait_for says which rotor is missing.
  ASSERT_TRUE(esc1.send(sample(4000, {24, 25, 26, 27})));
  EXPECT_EQ(server.wait_for(4000, 50, 0), 1u);
  EXPECT_EQ(server.wait_for(4000, 0, 1u), 0u);  // skipping rotor 0 (known late)
}

TEST_P(MotorWiring, ADeadEscsRotorCoastsWithTheFailureHalfLifeAndARestartedOneDrivesAgain) {
  const std::string name = unique_name("dead");
  MotorWiringServer server(name, 1);
  auto esc = std::make_unique<MotorWiringClient>(name, 0);
  ASSERT_TRUE(esc->connect());
  wait_connected(server, 1);
  ASSERT_TRUE(esc->send(sample(2000, {400, 400, 400, 400})));
  ASSERT_EQ(server.wait_for(2000, 1000, 0), 0u);
  WiredRotors rotors(1, 4, 0.0005, 0.1);
  rotors.tick(server, 2000, true);

  esc.reset();  // the process dies: the kernel closes its end
  for (int k = 0; k < 100 && server.rotor(0).connected; ++k) server.poll(10);
  ASSERT_FALSE(server.rotor(0).connected);
  EXPECT_EQ(server.rotor(0).disconnects, 1u);
  EXPECT_EQ(server.wait_for(4000, 0, 0), 0u);  // a disconnected rotor is not waited for
  // 0.2 s unpowered = 100 ticks: thrust halves every 0.1 s, so w = 400 / 2 (independent: 2^(-0.2/0.2)).
  for (std::uint64_t t = 4000; t <= 202000; t += 2000) rotors.tick(server, t, true);
  EXPECT_TRUE(rotors.coasting(0));
  EXPECT_NEAR(rotors.speed_radps(3, 0), 200.0, 1e-9);

  MotorWiringClient again(name, 0);  // restarted
  ASSERT_TRUE(again.connect());
  wait_connected(server, 1);
  EXPECT_EQ(server.rotor(0).connects, 2u);
  // Joined mid-tick: two substeps driven, the first two coast on from 200 rad/s.
  ASSERT_TRUE(again.send(sample(204000, {0, 1})));
  ASSERT_EQ(server.wait_for(204000, 1000, 0), 0u);
  rotors.tick(server, 204000, true);
  const double f = std::exp2(-0.0005 / 0.2);
  EXPECT_NEAR(rotors.speed_radps(0, 0), 200.0 * f, 1e-9);
  EXPECT_NEAR(rotors.speed_radps(1, 0), 200.0 * f * f, 1e-9);
  EXPECT_EQ(rotors.speed_radps(2, 0), 0.0);
  EXPECT_EQ(rotors.speed_radps(3, 0), 1.0);
  EXPECT_TRUE(rotors.coasting(0));
}

TEST_P(MotorWiring, MalformedMessagesAreCountedAndIgnored) {
  const std::string name = unique_name("bad");
  MotorWiringServer server(name, 2);
  MotorWiringClient wrong(name, 7);  // no such rotor
  ASSERT_TRUE(wrong.connect());
  for (int k = 0; k < 20; ++k) server.poll(10);
  EXPECT_EQ(server.connected_count(), 0);
  EXPECT_GE(server.bad_messages(), 1u);
}

TEST_P(MotorWiring, ASecondServerOnTheSameNameIsRefusedWithTheName) {
  const std::string name = unique_name("twice");
  MotorWiringServer first(name, 1);
  try {
    MotorWiringServer second(name, 1);
    FAIL() << "a second server listened on the same name";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

// A restarted ESC can connect before the kernel has closed its old connection: the new one
// replaces the old, and samples on it reach the right rotor.
TEST_P(MotorWiring, ARestartedEscReplacesItsStaleConnection) {
  const std::string name = unique_name("replace");
  MotorWiringServer server(name, 2);
  MotorWiringClient old0(name, 0), esc1(name, 1);
  ASSERT_TRUE(old0.connect());
  ASSERT_TRUE(esc1.connect());
  wait_connected(server, 2);
  MotorWiringClient new0(name, 0);  // rotor 0 again, the old connection still open
  ASSERT_TRUE(new0.connect());
  for (int k = 0; k < 50 && server.rotor(0).connects < 2; ++k) server.poll(10);
  ASSERT_EQ(server.rotor(0).connects, 2u);
  ASSERT_TRUE(new0.send(sample(2000, {5, 6, 7, 8})));
  ASSERT_TRUE(esc1.send(sample(2000, {9, 9, 9, 9})));
  EXPECT_EQ(server.wait_for(2000, 1000, 0), 0u);
  EXPECT_EQ(server.rotor(0).last.effective_speed_radps[3], 8.0);
  EXPECT_EQ(server.rotor(1).last.effective_speed_radps[0], 9.0);
  EXPECT_TRUE(server.rotor(1).connected);
}

// The ESCs of one process share a connection: their samples go in one flush, each reaches
// its rotor, and the connection's end unpowers them all.
TEST_P(MotorWiring, OneConnectionCarriesTheEscsOfOneProcess) {
  const std::string name = unique_name("shared");
  MotorWiringServer server(name, 3);
  auto escs = std::make_unique<MotorWiringClient>(name, std::vector<int>{0, 2});
  MotorWiringClient esc1(name, 1);
  ASSERT_TRUE(escs->connect());
  ASSERT_TRUE(esc1.connect());
  wait_connected(server, 3);
  MotorWiringSample a = sample(2000, {1, 2, 3, 4}), c = sample(2000, {7, 8, 9, 10});
  a.rotor = 0;
  c.rotor = 2;
  ASSERT_TRUE(escs->send(a));
  ASSERT_TRUE(escs->send(c));
  EXPECT_EQ(server.wait_for(2000, 50, 1u << 1), 0b101u) << "queued until the flush";
  ASSERT_TRUE(escs->flush());
  ASSERT_TRUE(esc1.send(sample(2000, {4, 5, 6, 7})));
  EXPECT_EQ(server.wait_for(2000, 1000, 0), 0u);
  EXPECT_EQ(server.rotor(0).last.effective_speed_radps[3], 4.0);
  EXPECT_EQ(server.rotor(2).last.effective_speed_radps[0], 7.0);
  EXPECT_EQ(server.bad_messages(), 0u);
  escs.reset();
  for (int k = 0; k < 100 && server.connected_count() > 1; ++k) server.poll(10);
  EXPECT_FALSE(server.rotor(0).connected);
  EXPECT_FALSE(server.rotor(2).connected);
  EXPECT_TRUE(server.rotor(1).connected);
}

INSTANTIATE_TEST_SUITE_P(UnixAndTcp, MotorWiring, ::testing::Values("unix", "tcp"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// TCP is a stream: a sample that arrives in two pieces is one sample, not two bad ones.
TEST(MotorWiringTcp, ASampleInPiecesIsOneSample) {
  const std::string name = address("pieces", "tcp");
  MotorWiringServer server(name, 1);
  MotorWiringClient esc(name, 0);
  ASSERT_TRUE(esc.connect());
  wait_connected(server, 1);
  // The same bytes as a client's, written by hand in two parts.
  const int raw = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(std::stoi(name.substr(name.rfind(':') + 1))));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(raw, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  MotorWiringSample hello;
  hello.rotor = 0;
  hello.hello = 1;
  ASSERT_EQ(::send(raw, &hello, sizeof hello, 0), static_cast<ssize_t>(sizeof hello));  // replaces esc's connection
  for (int k = 0; k < 50 && server.rotor(0).connects < 2; ++k) server.poll(10);
  MotorWiringSample s = sample(2000, {1, 2, 3, 4});
  const auto* bytes = reinterpret_cast<const char*>(&s);
  ASSERT_EQ(::send(raw, bytes, 50, 0), 50);
  for (int k = 0; k < 5; ++k) server.poll(10);
  EXPECT_FALSE(server.rotor(0).has_sample);
  ASSERT_EQ(::send(raw, bytes + 50, sizeof s - 50, 0), static_cast<ssize_t>(sizeof s - 50));
  EXPECT_EQ(server.wait_for(2000, 1000, 0), 0u);
  EXPECT_EQ(server.rotor(0).last.effective_speed_radps[3], 4.0);
  EXPECT_EQ(server.bad_messages(), 0u);
  ::close(raw);
}
