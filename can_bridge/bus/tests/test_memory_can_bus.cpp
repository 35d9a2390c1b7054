// The in-memory bus behaves as a vcan interface does for hil::can::SocketCan (the same
// cases as test_socketcan's bus tests, without a kernel): delivery to every other endpoint,
// the own echo only on request and in bus order, one stamp per frame from the bus's clock,
// kernel-like filters, bounded queues that count what they drop, and the two ways to wait.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "hil/can/memory_can_bus.hpp"

using namespace hil::can;

namespace {

Frame frame(std::uint32_t id, std::uint8_t first_byte = 0, bool extended = true) {
  Frame f;
  f.id = id;
  f.extended = extended;
  f.len = 2;
  f.data[0] = first_byte;
  f.data[1] = 0xC0;
  return f;
}

std::vector<std::uint32_t> drain_ids(CanBus& e, std::vector<bool>* own = nullptr) {
  std::vector<std::uint32_t> ids;
  Frame f;
  while (e.receive(f, 0)) {
    ids.push_back(f.id);
    if (own != nullptr) own->push_back(f.own);
  }
  return ids;
}

}  // namespace

TEST(MemoryCanBus, EveryOtherEndpointReceivesInOneBusOrder) {
  std::uint64_t now_us = 1000;
  MemoryCanBus bus([&] { return now_us; });
  MemoryCanEndpointOptions echo;
  echo.receive_own_messages = true;
  MemoryCanEndpoint a(bus, echo), b(bus), c(bus);
  ASSERT_EQ(bus.endpoint_count(), 3u);
  a.send(frame(1));
  now_us = 1005;
  b.send(frame(2));
  now_us = 1010;
  a.send(frame(3));
  std::vector<bool> a_own;
  EXPECT_EQ(drain_ids(a, &a_own), (std::vector<std::uint32_t>{1, 2, 3}));  // its own as their echo, in order
  EXPECT_EQ(a_own, (std::vector<bool>{true, false, true}));
  EXPECT_EQ(drain_ids(b), (std::vector<std::uint32_t>{1, 3}));  // not its own (no echo asked)
  EXPECT_EQ(drain_ids(c), (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(bus.frames_carried(), 3u);
  EXPECT_EQ(a.counters().tx_frames, 2u);
  EXPECT_EQ(a.counters().rx_frames, 3u);
  EXPECT_EQ(c.counters().rx_frames, 3u);
  EXPECT_EQ(c.counters().rx_timeouts, 1u);  // the drain's last poll
}

TEST(MemoryCanBus, OneStampPerFrameFromTheBusClock) {
  std::uint64_t now_us = 42;
  MemoryCanEndpointOptions echo;
  echo.receive_own_messages = true;
  MemoryCanBus bus([&] { return now_us; });
  MemoryCanEndpoint a(bus, echo), b(bus);
  Frame sent = frame(0x123456);
  sent.timestamp_us = 999;  // ignored by send
  a.send(sent);
  now_us = 50;
  Frame echo_frame, got;
  ASSERT_TRUE(a.receive(echo_frame, 0));
  ASSERT_TRUE(b.receive(got, 0));
  EXPECT_EQ(echo_frame.timestamp_us, 42u);
  EXPECT_EQ(got.timestamp_us, 42u);  // the same frame on the bus: the same stamp
  EXPECT_TRUE(echo_frame.own);
  EXPECT_FALSE(got.own);
  EXPECT_EQ(got.id, sent.id);
  EXPECT_EQ(got.len, sent.len);
  EXPECT_EQ(got.data[1], 0xC0);
}

TEST(MemoryCanBus, FiltersAreTheKernels) {
  MemoryCanBus bus;
  MemoryCanEndpointOptions esc;
  esc.filters = {Filter{10, 0x7F, true}};  // as hil-virtual-esc: frames of source node 10 only
  MemoryCanEndpoint tx(bus), rx(bus, esc);
  tx.send(frame(0x07040F0A));       // RPMCommand from node 10
  tx.send(frame(0x18040A14));       // a Status from node 20
  tx.send(frame(0x00A, 0, false));  // standard id 10: not extended
  tx.send(frame(0x1F00008A));       // a service frame from node 10 (low 7 bits 10)
  EXPECT_EQ(drain_ids(rx), (std::vector<std::uint32_t>{0x07040F0A, 0x1F00008A}));
  ASSERT_TRUE(rx.set_filters({}));  // an empty list receives nothing
  tx.send(frame(0x07040F0A));
  EXPECT_TRUE(drain_ids(rx).empty());
  const Filter standard[] = {Filter{0x100, 0x700, false}};
  ASSERT_TRUE(rx.set_filters(standard));
  tx.send(frame(0x123, 0, false));
  tx.send(frame(0x123));  // the same id, extended: no match
  tx.send(frame(0x223, 0, false));
  EXPECT_EQ(drain_ids(rx), (std::vector<std::uint32_t>{0x123}));
  ASSERT_TRUE(rx.clear_filters());
  tx.send(frame(0x223, 0, false));
  tx.send(frame(0x18040A14));
  EXPECT_EQ(drain_ids(rx).size(), 2u);
}

TEST(MemoryCanBus, CountsInvalidFramesAndAFullQueue) {
  MemoryCanBus bus;
  MemoryCanEndpointOptions small;
  small.queue_frames = 4;
  MemoryCanEndpoint tx(bus), rx(bus, small);
  Frame too_long = frame(1);
  too_long.len = 9;
  EXPECT_FALSE(tx.send(too_long));
  EXPECT_FALSE(tx.send(frame(0x800, 0, false)));  // beyond 11 bits
  EXPECT_FALSE(tx.send(frame(0x20000000)));       // beyond 29 bits
  EXPECT_EQ(tx.counters().tx_errors, 3u);
  EXPECT_EQ(tx.counters().tx_frames, 0u);
  for (std::uint8_t k = 0; k < 6; ++k) EXPECT_TRUE(tx.send(frame(k)));
  EXPECT_EQ(rx.queued(), 4u);
  EXPECT_EQ(rx.counters().rx_dropped, 2u);  // the newest, as a full socket buffer
  EXPECT_EQ(drain_ids(rx), (std::vector<std::uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(tx.counters().tx_frames + 0u, rx.counters().rx_frames + rx.counters().rx_dropped);
}

TEST(MemoryCanBus, AnIdleHookRunsTheOtherNodesInsteadOfWaiting) {
  std::uint64_t now_us = 0;
  MemoryCanBus bus([&] { return now_us; });
  MemoryCanEndpoint bridge(bus), esc(bus);
  int hook_calls = 0;
  bus.set_idle_hook([&](int timeout_ms) {
    ++hook_calls;
    now_us += static_cast<std::uint64_t>(timeout_ms) * 1000;  // simulated time passes
    Frame f;
    if (esc.receive(f, 20)) esc.send(frame(f.id + 1));  // no nested hook: it just polls
  });
  Frame got;
  EXPECT_FALSE(bridge.receive(got, 0));  // a poll never calls the hook
  EXPECT_EQ(hook_calls, 0);
  bridge.send(frame(100));
  ASSERT_TRUE(bridge.receive(got, 20));  // the hook answered
  EXPECT_EQ(got.id, 101u);
  EXPECT_EQ(got.timestamp_us, 20'000u);
  EXPECT_EQ(hook_calls, 1);
  EXPECT_FALSE(bridge.receive(got, 20));  // nothing to answer: a timeout, counted
  EXPECT_EQ(hook_calls, 2);
  EXPECT_EQ(bridge.counters().rx_timeouts, 2u);
}

TEST(MemoryCanBus, WithoutAHookReceiveWaitsForAnotherThread) {
  MemoryCanBus bus;
  MemoryCanEndpoint a(bus), b(bus);
  Frame got;
  EXPECT_FALSE(b.receive(got, 5));
  EXPECT_EQ(b.counters().rx_timeouts, 1u);
  std::thread sender([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    a.send(frame(7));
  });
  EXPECT_TRUE(b.receive(got, 5000));
  sender.join();
  EXPECT_EQ(got.id, 7u);
}

TEST(MemoryCanBus, AnEndpointThatIsGoneReceivesNothing) {
  MemoryCanBus bus;
  MemoryCanEndpoint a(bus);
  {
    MemoryCanEndpoint b(bus);
    EXPECT_EQ(bus.endpoint_count(), 2u);
  }
  EXPECT_EQ(bus.endpoint_count(), 1u);
  EXPECT_TRUE(a.send(frame(1)));  // a bus without listeners still carries it
  EXPECT_EQ(bus.frames_carried(), 1u);
}

TEST(CanBusFormat, CandumpNotation) {
  EXPECT_EQ(format_frame(frame(0x12345678, 0xDE)), "12345678#DEC0");
  EXPECT_EQ(format_frame(frame(0x123, 0x01, false)), "123#01C0");
}

TEST(MemoryCanBus, WaitReadableLeavesTheFrameQueued) {
  MemoryCanBus bus;
  MemoryCanEndpoint a(bus), b(bus);
  EXPECT_FALSE(b.wait_readable(0));
  a.send(frame(3));
  EXPECT_TRUE(b.wait_readable(0));
  EXPECT_TRUE(b.wait_readable(10));
  EXPECT_EQ(b.queued(), 1u);
  Frame got;
  EXPECT_TRUE(b.receive(got, 0));
  EXPECT_EQ(got.id, 3u);
  EXPECT_EQ(b.counters().rx_timeouts, 0u);
}
