// The drills' CAN fault link, checked against independent computations: the observed loss
// and corruption fractions against the binomial distribution of the rate, the decision of a
// frame against the same frame in another order or among other frames, corruption against
// the codec's receiver (which must drop the transfer and count it), latency against the
// clock, and the lost-Status accounting against the transfers actually destroyed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <random>
#include <vector>

#include "hil/can/can_fault_link.hpp"
#include "hil/can/memory_can_bus.hpp"
#include "hil/can/receiver.hpp"
#include "hil/can/transmit.hpp"

using namespace hil::can;

namespace {

const std::vector<std::uint8_t> kEscs = {20, 21, 22, 23, 24, 25};

// Distinct frames as a bridge sends them: one per (command, transfer id) pair.
std::vector<Frame> distinct_frames(std::size_t n) {
  std::vector<Frame> frames(n);
  for (std::size_t k = 0; k < n; ++k) {
    Frame& f = frames[k];
    f.id = make_message_can_id(7, RPMCommand::kDataTypeId, 10);
    f.len = 8;
    for (int b = 0; b < 7; ++b) f.data[b] = static_cast<std::uint8_t>(k >> (8 * b));
    f.data[7] = make_tail_byte(true, true, false, static_cast<std::uint8_t>(k));
  }
  return frames;
}

TxFrames status_frames(std::uint8_t node_id, std::uint8_t tid, std::int32_t rpm) {
  EscStatus s;
  s.rpm = rpm;
  s.esc_index = static_cast<std::uint8_t>(node_id - 20);
  TxFrames out;
  EXPECT_EQ(encode_frames(s, make_header<EscStatus>(24, node_id, tid), out), TxResult::kOk);
  return out;
}

// Five standard deviations of a binomial count: a false alarm about once in 3.5 million.
double binomial_bound(double n, double p) { return 5.0 * std::sqrt(n * p * (1.0 - p)); }

}  // namespace

TEST(CanFaultLink, LossFractionOver1e5FramesIsTheRate) {
  MemoryCanBus bus;
  MemoryCanEndpointOptions big;
  big.queue_frames = 200'000;
  MemoryCanEndpoint bridge(bus), esc(bus, big);
  CanFaultLink link(7, kEscs);
  const double p = 0.1;
  link.set_rates({.loss = p});
  const std::vector<Frame> frames = distinct_frames(100'000);
  link.send(frames, 0, bridge);
  // Independent count: what reached the other endpoint.
  const double n = static_cast<double>(frames.size());
  const double lost = n - static_cast<double>(esc.queued());
  std::cout << "lost " << lost << " of " << n << " frames at rate " << p << " (expected " << n * p << " +- "
            << binomial_bound(n, p) << ")\n";
  EXPECT_NEAR(lost, n * p, binomial_bound(n, p));
  EXPECT_EQ(link.counters().lost_frames, frames.size() - esc.queued());
  EXPECT_EQ(link.counters().corrupted_frames, 0u);
  EXPECT_EQ(esc.counters().rx_dropped, 0u);
}

TEST(CanFaultLink, CorruptionFractionOver1e5FramesIsTheRateAndOnlyTheToggleBitChanges) {
  CanFaultLink link(3, kEscs);
  const double p = 0.05;
  link.set_rates({.corruption = p});
  const std::vector<Frame> frames = distinct_frames(100'000);
  std::size_t corrupted = 0;
  for (const Frame& original : frames) {
    Frame f = original;
    ASSERT_TRUE(link.receive(f));  // corruption never loses a frame
    if (std::equal(f.data, f.data + f.len, original.data)) continue;
    ++corrupted;
    ASSERT_EQ(f.data[7] ^ original.data[7], 0x20);  // the tail's toggle bit
    ASSERT_TRUE(std::equal(f.data, f.data + 7, original.data));
    ASSERT_EQ(f.id, original.id);
  }
  const double n = static_cast<double>(frames.size());
  std::cout << "corrupted " << corrupted << " of " << n << " frames at rate " << p << " (expected " << n * p << " +- "
            << binomial_bound(n, p) << ")\n";
  EXPECT_NEAR(static_cast<double>(corrupted), n * p, binomial_bound(n, p));
  EXPECT_EQ(link.counters().corrupted_frames, corrupted);
}

TEST(CanFaultLink, TheSameFrameGetsTheSameDecisionWhateverTheOrder) {
  const std::vector<Frame> frames = distinct_frames(5000);
  auto decide = [&](const std::vector<std::size_t>& order, std::uint64_t seed) {
    CanFaultLink link(seed, kEscs);
    link.set_rates({.loss = 0.2, .corruption = 0.2});
    std::vector<CanFaultHit> hit(frames.size());
    for (std::size_t k : order) {
      Frame f = frames[k];
      hit[k] = link.hit(f);
    }
    return hit;
  };
  std::vector<std::size_t> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  const std::vector<CanFaultHit> in_order = decide(order, 11);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(99));
  EXPECT_EQ(decide(order, 11), in_order);
  // Among other frames (each frame twice, interleaved): still its own decision.
  std::vector<std::size_t> doubled = order;
  doubled.insert(doubled.end(), order.rbegin(), order.rend());
  EXPECT_EQ(decide(doubled, 11), in_order);
  // Another seed decides otherwise (about 2 * 0.2 * 0.8 + ... of the frames differ).
  const std::vector<CanFaultHit> other = decide(order, 12);
  const auto differ = std::inner_product(other.begin(), other.end(), in_order.begin(), std::size_t{0}, std::plus<>(),
                                         [](CanFaultHit a, CanFaultHit b) { return a != b ? 1u : 0u; });
  EXPECT_GT(differ, frames.size() / 5);
  // The decision is the hash's: a frame is lost exactly when uniform(seed, frame, 1) < loss.
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const bool lost = CanFaultLink::uniform(11, frames[k], CanFaultLink::kSaltLoss) < 0.2;
    ASSERT_EQ(in_order[k] == CanFaultHit::kLost, lost) << k;
  }
}

TEST(CanFaultLink, ACorruptedStatusIsDroppedAndCountedByTheCodecAndNotWaitedFor) {
  Receiver rx(10);
  ASSERT_TRUE(rx.add_type<EscStatus>());
  CanFaultLink link(1, kEscs);
  Transfer t;
  // A sound Status first: the receiver completes it.
  for (const Frame& f : status_frames(21, 0, 1000).view()) rx.accept(f, 0, t);
  ASSERT_EQ(rx.counters().transfers_completed, 1u);
  // Every frame of the next one corrupted: no transfer, reception errors counted.
  link.set_rates({.corruption = 1.0});
  const TxFrames next = status_frames(21, 1, 2000);
  ASSERT_EQ(next.count, 3u);  // a multi-frame transfer: toggles 0, 1, 0
  for (Frame f : next.view()) {
    ASSERT_TRUE(link.receive(f));
    rx.accept(f, 1000, t);
  }
  EXPECT_EQ(rx.counters().transfers_completed, 1u);
  EXPECT_GE(rx.counters().errors(), 1u);
  EXPECT_EQ(link.counters().corrupted_frames, 3u);
  EXPECT_EQ(link.status_lost(1), 1u);  // one transfer, three frames hit
  EXPECT_EQ(link.status_lost(0), 0u);
  // A single frame (tail 0xC0 | tid -> 0xE0 | tid): dropped too.
  Frame single;
  single.id = make_message_can_id(24, NodeStatus::kDataTypeId, 21);
  single.len = 1;
  single.data[0] = make_tail_byte(true, true, false, 4);
  ASSERT_TRUE(link.receive(single));
  EXPECT_EQ(single.data[0], 0xE4);
  // The faults end: the next Status completes again.
  link.set_rates({});
  for (Frame f : status_frames(21, 2, 3000).view()) {
    ASSERT_TRUE(link.receive(f));
    rx.accept(f, 2000, t);
  }
  EXPECT_EQ(rx.counters().transfers_completed, 2u);
  EXPECT_EQ(link.status_lost(1), 1u);
}

TEST(CanFaultLink, LostStatusIsCountedOncePerTransferOfAConfiguredEsc) {
  CanFaultLink link(5, kEscs);
  link.set_rates({.loss = 1.0});
  for (Frame f : status_frames(23, 9, 1500).view()) EXPECT_FALSE(link.receive(f));
  for (Frame f : status_frames(23, 10, 1500).view()) EXPECT_FALSE(link.receive(f));
  EXPECT_EQ(link.status_lost(3), 2u);
  EXPECT_EQ(link.counters().lost_frames, 6u);
  // Not a Status, or not one of the ESCs: lost, but no Status is missing.
  Frame ext;
  ext.id = make_message_can_id(24, EscStatusExtended::kDataTypeId, 23);
  ext.len = 8;
  ext.data[7] = make_tail_byte(true, true, false, 11);
  EXPECT_FALSE(link.receive(ext));
  for (Frame f : status_frames(40, 12, 1500).view()) EXPECT_FALSE(link.receive(f));
  EXPECT_EQ(link.status_lost(3), 2u);
  for (std::size_t i : {0u, 1u, 2u, 4u, 5u}) EXPECT_EQ(link.status_lost(i), 0u);
}

TEST(CanFaultLink, LatencyReleasesFramesAtTheirTimeInTheOrderSent) {
  std::uint64_t now_us = 0;
  MemoryCanBus bus([&] { return now_us; });
  MemoryCanEndpoint bridge(bus), esc(bus);
  CanFaultLink link(1, kEscs, /*delay_capacity_frames=*/2);  // small: it must grow, in order
  link.set_rates({.latency_s = 0.02});
  const std::vector<Frame> frames = distinct_frames(6);
  link.send(std::span(frames).first(3), 1000, bridge);
  link.send(std::span(frames).subspan(3), 3000, bridge);
  EXPECT_EQ(link.frames_held(), 6u);
  EXPECT_EQ(link.counters().delayed_frames, 6u);
  EXPECT_EQ(link.counters().delay_queue_grown, 2u);  // 2 -> 4 -> 8
  Frame got;
  now_us = 20'999;
  link.release_due(now_us, bridge);
  EXPECT_FALSE(esc.receive(got, 0));  // 1 us early
  now_us = 21'000;
  link.release_due(now_us, bridge);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(esc.receive(got, 0));
    EXPECT_EQ(got.data[0], k);
    EXPECT_EQ(got.timestamp_us, 21'000u);  // on the bus 20 ms after it was sent
  }
  EXPECT_FALSE(esc.receive(got, 0));
  now_us = 30'000;
  link.release_due(now_us, bridge);
  for (int k = 3; k < 6; ++k) {
    ASSERT_TRUE(esc.receive(got, 0));
    EXPECT_EQ(got.data[0], k);
  }
  EXPECT_EQ(link.frames_held(), 0u);
  // Without latency a frame goes at once.
  link.set_rates({});
  link.send(std::span(frames).first(1), 40'000, bridge);
  EXPECT_TRUE(esc.receive(got, 0));
  EXPECT_EQ(link.counters().delayed_frames, 6u);
}
