// Tests of hil_socketcan. Where this kernel has no SocketCAN the bus tests skip (they run for
// real in ctest's sandbox.socketcan, inside sandbox/run-in-vcan-sandbox, which sets
// HIL_SOCKETCAN_REQUIRED=1 so that a skip would be a failure there).
//
// Several processes may share vcan0 (ctest -j on a host with vcan): every frame a test sends
// carries a tag of this process in the id's top bits, and every receiver filters on it.
#include "hil/can/socketcan.hpp"

#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace hil::can {
namespace {

using Clock = std::chrono::steady_clock;

std::string test_interface() {
  const char* env = std::getenv("HIL_CAN_IFACE");
  return env != nullptr && *env != '\0' ? env : "vcan0";
}

bool socketcan_required() {
  const char* env = std::getenv("HIL_SOCKETCAN_REQUIRED");
  return env != nullptr && std::string(env) == "1";
}

uint64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000u + static_cast<uint64_t>(ts.tv_nsec) / 1000u;
}

// Extended ids: bits 28..12 = this process's tag, bits 11..0 = the test's own id.
constexpr uint32_t kTagMask = 0x1FFFF000u;
uint32_t tag() { return (static_cast<uint32_t>(::getpid()) & 0x1FFFFu) << 12; }
uint32_t tagged(uint32_t low) { return tag() | (low & 0xFFFu); }
SocketCanOptions tagged_only() {
  SocketCanOptions o;
  o.filters = {Filter{tag(), kTagMask, true}};
  return o;
}

Frame make_frame(uint32_t id, std::initializer_list<uint8_t> bytes, bool extended = true) {
  Frame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data);
  return f;
}

// ---- no bus needed -----------------------------------------------------------------------

TEST(SocketCanFormat, CandumpNotation) {
  EXPECT_EQ(format_frame(make_frame(0x12345678, {0xDE, 0xAD, 0xBE, 0xEF})), "12345678#DEADBEEF");
  EXPECT_EQ(format_frame(make_frame(0x0804060A, {0xE8, 0x0F, 0x40, 0x7B, 0x82, 0xE8, 0x0F, 0xC3})), "0804060A#E80F407B82E80FC3");
  EXPECT_EQ(format_frame(make_frame(0x123, {0x01}, false)), "123#01");
  EXPECT_EQ(format_frame(make_frame(0x1, {})), "00000001#");
}

TEST(SocketCanOpen, InvalidInterfaceNameIsRejected) {
  try {
    SocketCan s("a_name_far_too_long_for_ifnamsiz");
    FAIL() << "no exception";
  } catch (const SocketCanError& e) {
    EXPECT_EQ(e.errno_value(), EINVAL);
    EXPECT_NE(std::string(e.what()).find("a_name_far_too_long_for_ifnamsiz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SocketCan(""), SocketCanError);
}

// Runs everywhere: without SocketCAN the constructor must say so; with it, a missing
// interface must be named with ENODEV.
TEST(SocketCanOpen, ErrorNamesInterfaceAndErrno) {
  const std::string missing = "hilnosuch0";
  try {
    SocketCan s(missing);
    FAIL() << "opening '" << missing << "' did not throw";
  } catch (const SocketCanError& e) {
    const std::string what = e.what();
    std::printf("message: %s\n", what.c_str());
    EXPECT_EQ(e.interface_name(), missing);
    EXPECT_NE(what.find("'" + missing + "'"), std::string::npos) << what;
    EXPECT_NE(what.find("errno " + std::to_string(e.errno_value())), std::string::npos) << what;
    if (socketcan_available()) {
      EXPECT_EQ(e.errno_value(), ENODEV) << what;
      EXPECT_NE(what.find("no such interface"), std::string::npos) << what;
    } else {
      EXPECT_EQ(e.errno_value(), EAFNOSUPPORT) << what;
      EXPECT_NE(what.find("this kernel has no SocketCAN (AF_CAN)"), std::string::npos) << what;
      EXPECT_NE(what.find("run inside the vcan sandbox"), std::string::npos) << what;
    }
  }
}

// ---- on the bus ----------------------------------------------------------------------------

class SocketCanBus : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!socketcan_available()) {
      if (socketcan_required()) FAIL() << "HIL_SOCKETCAN_REQUIRED=1 but this kernel has no SocketCAN";
      GTEST_SKIP() << "this kernel has no SocketCAN (AF_CAN); these tests run in ctest's sandbox.socketcan "
                      "(sandbox/run-in-vcan-sandbox)";
    }
    iface_ = test_interface();
  }
  std::string iface_;
};

TEST_F(SocketCanBus, ExtendedFrameReachesOtherSocket) {
  SocketCan tx(iface_, tagged_only());
  SocketCan rx(iface_, tagged_only());
  EXPECT_EQ(tx.interface_name(), iface_);
  EXPECT_GT(tx.interface_index(), 0);
  EXPECT_GE(tx.fd(), 0);

  const Frame sent = make_frame(tagged(0x678), {0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x03, 0x04});
  const uint64_t before_us = realtime_us();
  ASSERT_TRUE(tx.send(sent));
  Frame got;
  ASSERT_TRUE(rx.receive(got, 2000));
  const uint64_t after_us = realtime_us();

  EXPECT_EQ(got.id, sent.id);
  EXPECT_TRUE(got.extended);
  ASSERT_EQ(got.len, 8);
  EXPECT_EQ(std::memcmp(got.data, sent.data, 8), 0);
  // The kernel's receive stamp lies between the send and our reading of the clock.
  EXPECT_GE(got.timestamp_us + 2000, before_us);
  EXPECT_LE(got.timestamp_us, after_us + 2000);

  EXPECT_EQ(tx.counters().tx_frames, 1u);
  EXPECT_EQ(rx.counters().rx_frames, 1u);
  EXPECT_EQ(tx.tx_errors(), 0u);
  EXPECT_EQ(rx.rx_errors(), 0u);
  EXPECT_EQ(tx.would_block(), 0u);

  // The sender does not see its own frame by default.
  Frame own;
  EXPECT_FALSE(tx.receive(own, 50));
}

TEST_F(SocketCanBus, ShortAndStandardFrames) {
  SocketCan tx(iface_);
  SocketCanOptions std_only;
  std_only.filters = {Filter{0x5A5, 0x7FF, false}};
  SocketCan rx(iface_, std_only);
  ASSERT_TRUE(tx.send(make_frame(0x5A5, {0x42, 0x43}, false)));
  ASSERT_TRUE(tx.send(make_frame(0x5A5, {}, false)));
  Frame got;
  ASSERT_TRUE(rx.receive(got, 2000));
  EXPECT_FALSE(got.extended);
  EXPECT_EQ(got.id, 0x5A5u);
  ASSERT_EQ(got.len, 2);
  EXPECT_EQ(got.data[0], 0x42);
  EXPECT_EQ(got.data[1], 0x43);
  EXPECT_EQ(got.data[2], 0);
  ASSERT_TRUE(rx.receive(got, 2000));
  EXPECT_EQ(got.len, 0);
}

TEST_F(SocketCanBus, ReceiveOwnMessagesOption) {
  SocketCanOptions o = tagged_only();
  o.receive_own_messages = true;
  SocketCan s(iface_, o);
  ASSERT_TRUE(s.send(make_frame(tagged(0x11), {7})));
  Frame got;
  ASSERT_TRUE(s.receive(got, 2000));
  EXPECT_EQ(got.id, tagged(0x11));
  EXPECT_EQ(got.data[0], 7);
  EXPECT_TRUE(got.own);
}

// With its own frames echoed, one socket sees the whole bus once, in bus order: its own frames
// marked (MSG_CONFIRM), interleaved with the others' as they were sent, stamps never going back.
TEST_F(SocketCanBus, OwnFramesComeBackMarkedAndInBusOrder) {
  SocketCanOptions o = tagged_only();
  o.receive_own_messages = true;
  SocketCan me(iface_, o);
  SocketCan other(iface_, tagged_only());
  ASSERT_TRUE(me.send(make_frame(tagged(0x21), {1})));
  ASSERT_TRUE(other.send(make_frame(tagged(0x22), {2})));
  ASSERT_TRUE(me.send(make_frame(tagged(0x23), {3})));
  const bool own[] = {true, false, true};
  uint64_t last_us = 0;
  for (int i = 0; i < 3; ++i) {
    Frame got;
    ASSERT_TRUE(me.receive(got, 2000)) << i;
    EXPECT_EQ(got.id, tagged(static_cast<uint32_t>(0x21 + i))) << i;
    EXPECT_EQ(got.own, own[i]) << i;
    EXPECT_GE(got.timestamp_us, last_us) << i;
    last_us = got.timestamp_us;
  }
  Frame none;
  EXPECT_FALSE(me.receive(none, 50));
  Frame theirs;
  ASSERT_TRUE(other.receive(theirs, 2000));  // the other socket gets mine, not marked as its own
  EXPECT_FALSE(theirs.own);
}

TEST_F(SocketCanBus, ReceiveTimesOut) {
  SocketCan rx(iface_, tagged_only());
  Frame got;
  got.id = 0xABC;
  auto t0 = Clock::now();
  EXPECT_FALSE(rx.receive(got, 0));
  auto t1 = Clock::now();
  EXPECT_FALSE(rx.receive(got, 150));
  auto t2 = Clock::now();
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::printf("measure: receive(0) %.3f ms, receive(150) %.1f ms\n", ms(t1 - t0), ms(t2 - t1));
  EXPECT_LT(ms(t1 - t0), 50.0);
  EXPECT_GE(ms(t2 - t1), 140.0);
  EXPECT_LT(ms(t2 - t1), 3000.0);
  EXPECT_EQ(got.id, 0xABCu) << "a failed receive must not write the frame";
  EXPECT_EQ(rx.counters().rx_timeouts, 2u);
  EXPECT_EQ(rx.rx_errors(), 0u);
}

TEST_F(SocketCanBus, InvalidFramesAreCountedNotSent) {
  SocketCan tx(iface_, tagged_only());
  SocketCan rx(iface_, tagged_only());
  Frame too_long = make_frame(tagged(1), {1, 2, 3, 4, 5, 6, 7, 8});
  too_long.len = 9;
  EXPECT_FALSE(tx.send(too_long));
  EXPECT_EQ(tx.last_errno(), EINVAL);
  EXPECT_FALSE(tx.send(make_frame(0x20000000, {1})));    // > 29 bits
  EXPECT_FALSE(tx.send(make_frame(0x800, {1}, false)));  // > 11 bits
  EXPECT_EQ(tx.tx_errors(), 3u);
  EXPECT_EQ(tx.counters().tx_frames, 0u);
  Frame got;
  EXPECT_FALSE(rx.receive(got, 50));
}

TEST_F(SocketCanBus, FiltersSelectFrames) {
  SocketCan tx(iface_);
  SocketCanOptions o;
  o.filters = {Filter{tagged(0x100), 0x1FFFFFFF, true}};
  SocketCan rx(iface_, o);
  ASSERT_TRUE(tx.send(make_frame(tagged(0x200), {2})));
  ASSERT_TRUE(tx.send(make_frame(tagged(0x100), {1})));
  Frame got;
  ASSERT_TRUE(rx.receive(got, 2000));
  EXPECT_EQ(got.id, tagged(0x100));
  EXPECT_FALSE(rx.receive(got, 50));

  // An empty list receives nothing; clear_filters() receives everything again.
  ASSERT_TRUE(rx.set_filters({}));
  ASSERT_TRUE(tx.send(make_frame(tagged(0x100), {1})));
  EXPECT_FALSE(rx.receive(got, 50));
  ASSERT_TRUE(rx.clear_filters());
  ASSERT_TRUE(tx.send(make_frame(tagged(0x300), {3})));
  bool seen = false;
  for (int i = 0; i < 100 && !seen; ++i) {  // other processes' frames may come first
    ASSERT_TRUE(rx.receive(got, 2000));
    seen = got.id == tagged(0x300);
  }
  EXPECT_TRUE(seen);
}

TEST_F(SocketCanBus, BurstArrivesInOrderWithMonotonicStamps) {
  SocketCan tx(iface_, tagged_only());
  SocketCan rx(iface_, tagged_only());
  constexpr int n = 64;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(tx.send(make_frame(tagged(static_cast<uint32_t>(i)), {static_cast<uint8_t>(i)}))) << i;
  }
  uint64_t last_us = 0;
  for (int i = 0; i < n; ++i) {
    Frame got;
    ASSERT_TRUE(rx.receive(got, 2000)) << i;
    EXPECT_EQ(got.id, tagged(static_cast<uint32_t>(i)));
    EXPECT_EQ(got.data[0], i);
    EXPECT_GE(got.timestamp_us, last_us);
    last_us = got.timestamp_us;
  }
  EXPECT_EQ(rx.counters().rx_dropped, 0u);
}

TEST_F(SocketCanBus, MoveKeepsTheSocket) {
  SocketCan a(iface_, tagged_only());
  const int fd = a.fd();
  SocketCan b(std::move(a));
  EXPECT_EQ(b.fd(), fd);
  EXPECT_EQ(a.fd(), -1);  // NOLINT(bugprone-use-after-move): moved-from state is specified
  EXPECT_FALSE(a.send(make_frame(tagged(1), {1})));
  SocketCan c(iface_, tagged_only());
  c = std::move(b);
  EXPECT_EQ(c.fd(), fd);
  SocketCan rx(iface_, tagged_only());
  ASSERT_TRUE(c.send(make_frame(tagged(5), {5})));
  Frame got;
  ASSERT_TRUE(rx.receive(got, 2000));
  EXPECT_EQ(got.id, tagged(5));
}

TEST_F(SocketCanBus, NonCanInterfaceIsRejected) {
  try {
    SocketCan s("lo");
    FAIL() << "no exception for lo";
  } catch (const SocketCanError& e) {
    EXPECT_NE(std::string(e.what()).find("not a CAN interface"), std::string::npos) << e.what();
  }
}

// Round trip of a frame between two sockets: this thread sends, an echo thread answers with
// id + 1, this thread receives. Reports median/p90/max.
TEST_F(SocketCanBus, MeasureRoundTrip) {
  SocketCan a(iface_);
  ASSERT_TRUE(a.set_filters({}));  // sends only
  SocketCanOptions echo_opts;
  echo_opts.filters = {Filter{tagged(0x001), 0x1FFFFFFF, true}};
  SocketCan b(iface_, echo_opts);
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    Frame f;
    while (!stop.load()) {
      if (b.receive(f, 100)) {
        f.id = tagged(0x002);
        b.send(f);
      }
    }
  });
  SocketCanOptions reply_opts;
  reply_opts.filters = {Filter{tagged(0x002), 0x1FFFFFFF, true}};
  SocketCan reply(iface_, reply_opts);

  constexpr int n = 200;
  std::vector<double> rtt_us;
  rtt_us.reserve(n);
  int lost = 0;
  for (int i = 0; i < n; ++i) {
    Frame ping = make_frame(tagged(0x001), {static_cast<uint8_t>(i), 0xAA});
    const auto t0 = Clock::now();
    ASSERT_TRUE(a.send(ping));
    Frame pong;
    if (!reply.receive(pong, 2000)) {
      ++lost;
      continue;
    }
    const auto t1 = Clock::now();
    EXPECT_EQ(pong.data[0], static_cast<uint8_t>(i));
    rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  stop = true;
  echo.join();
  ASSERT_EQ(lost, 0);
  std::sort(rtt_us.begin(), rtt_us.end());
  const double median = rtt_us[rtt_us.size() / 2];
  const double p90 = rtt_us[rtt_us.size() * 9 / 10];
  std::printf("measure: frame round trip (2 sockets, echo thread) over %d: median %.1f us, p90 %.1f us, max %.1f us\n", n, median,
              p90, rtt_us.back());
  RecordProperty("rtt_median_us", std::to_string(median));
  EXPECT_LT(median, 100000.0);
}

}  // namespace
}  // namespace hil::can
