// Bounded randomized ("fuzz") tests of the receiver: arbitrary frame sequences must never crash
// it or break the counter invariants (receiver_harness.hpp). ~1.5 s in total.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <vector>

#include "receiver_harness.hpp"
#include "test_util.hpp"

namespace hil::can {
namespace {

using Clock = std::chrono::steady_clock;

// A valid transfer of a random type from `source`, as frames.
TxFrames random_transfer(std::mt19937_64& rng, std::uint8_t source, std::uint8_t destination, std::uint8_t tid,
                         std::vector<std::uint8_t>& payload_out, AcceptedType& type_out) {
  type_out = fuzz::kTypes[rng() % fuzz::kTypes.size()];
  const std::size_t size = type_out.max_payload_bytes == 0 ? 0 : rng() % (type_out.max_payload_bytes + 1u);
  payload_out.resize(size);
  for (auto& b : payload_out) b = static_cast<std::uint8_t>(rng());
  TransferHeader h;
  h.kind = type_out.kind;
  h.data_type_id = type_out.data_type_id;
  h.data_type_signature = type_out.data_type_signature;
  h.priority = static_cast<std::uint8_t>(rng() % 32);
  h.source_node_id = source;
  h.destination_node_id = destination;
  h.transfer_id = tid;
  TxFrames frames;
  EXPECT_EQ(build_frames(h, payload_out, frames), TxResult::kOk);
  return frames;
}

TEST(Fuzz, RandomBytes) {
  std::mt19937_64 rng(7);
  const auto stop = Clock::now() + std::chrono::milliseconds(400);
  int runs = 0;
  while (Clock::now() < stop && runs < 200000) {
    std::vector<std::uint8_t> input(rng() % (fuzz::kRecordBytes * 64));
    for (auto& b : input) b = static_cast<std::uint8_t>(rng());
    // Small time steps most of the time, so that multi-frame sessions live long enough.
    for (std::size_t at = 0; at + fuzz::kRecordBytes <= input.size(); at += fuzz::kRecordBytes) {
      if (rng() % 16 != 0) input[at + 14] = 0;
      if (rng() % 4 != 0) input[at + 4] = static_cast<std::uint8_t>(rng() % 9);
    }
    fuzz::Harness monitor(0);
    ASSERT_TRUE(monitor.feed_bytes(input));
    fuzz::Harness node(42);
    ASSERT_TRUE(node.feed_bytes(input));
    ++runs;
  }
  EXPECT_GT(runs, 100);
}

// Many senders, their frames interleaved at random (order kept per transfer): every transfer
// arrives intact as long as no more than kSlotCount multi-frame transfers are open at once.
TEST(Fuzz, InterleavedValidTransfersAllArrive) {
  std::mt19937_64 rng(11);
  fuzz::Harness h(0);
  std::uint64_t now = 1;
  std::uint64_t expected_completions = 0;
  const auto stop = Clock::now() + std::chrono::milliseconds(400);
  std::array<std::uint8_t, 128> next_tid{};
  while (Clock::now() < stop) {
    struct Pending {
      TxFrames frames;
      std::size_t next = 0;
      std::vector<std::uint8_t> payload;
      AcceptedType type;
    };
    std::vector<Pending> open;
    // Distinct sources -> distinct keys; at most kSlotCount at once.
    const std::size_t n = 1 + rng() % Receiver::kSlotCount;
    std::vector<std::uint8_t> sources;
    for (std::uint8_t s = 1; s <= kNodeIdMax; ++s) sources.push_back(s);
    std::shuffle(sources.begin(), sources.end(), rng);
    for (std::size_t i = 0; i < n; ++i) {
      Pending p;
      const std::uint8_t src = sources[i];
      p.frames = random_transfer(rng, src, static_cast<std::uint8_t>(1 + rng() % 127), next_tid[src]++, p.payload, p.type);
      open.push_back(std::move(p));
    }
    expected_completions += n;
    while (!open.empty()) {
      const std::size_t k = rng() % open.size();
      Pending& p = open[k];
      ASSERT_TRUE(h.feed(p.frames.frames[p.next++], now++));
      if (p.next == p.frames.count) {
        const Transfer& t = h.last_transfer();
        ASSERT_EQ(h.receiver().counters().dropped(), 0u);
        ASSERT_EQ(t.data_type_id, p.type.data_type_id);
        ASSERT_EQ(t.kind, p.type.kind);
        ASSERT_EQ(std::vector<std::uint8_t>(t.payload_view().begin(), t.payload_view().end()), p.payload);
        open.erase(open.begin() + static_cast<long>(k));
      }
    }
  }
  EXPECT_EQ(h.receiver().counters().transfers_completed, expected_completions);
  EXPECT_EQ(h.receiver().slots_in_use(), 0u);
  EXPECT_TRUE(h.check());
}

// Valid traffic with damage: dropped, duplicated, reordered and corrupted frames, wrong tails,
// lengths and ids, time jumps over the 2 s timeout, overlapping transfers from one source.
TEST(Fuzz, DamagedTrafficKeepsCountersConsistent) {
  std::mt19937_64 rng(13);
  fuzz::Harness monitor(0);
  fuzz::Harness node(42);
  std::uint64_t now = 1;
  std::uint64_t frames = 0;
  const auto stop = Clock::now() + std::chrono::milliseconds(700);
  std::vector<Frame> pool;
  while (Clock::now() < stop) {
    pool.clear();
    const std::size_t transfers = 1 + rng() % 40;
    for (std::size_t i = 0; i < transfers; ++i) {
      std::vector<std::uint8_t> payload;
      AcceptedType type;
      const auto src = static_cast<std::uint8_t>(rng() % 8 == 0 ? 0 : 1 + rng() % 60);  // few sources: collisions
      const TxFrames f =
          random_transfer(rng, src == 0 ? 1 : src, static_cast<std::uint8_t>(rng() % 4 == 0 ? 42 : 1 + rng() % 127),
                          static_cast<std::uint8_t>(rng() % 32), payload, type);
      for (std::size_t j = 0; j < f.count; ++j) pool.push_back(f.frames[j]);
    }
    // Interleave: random adjacent swaps keep most of the order.
    for (std::size_t s = 0; s < pool.size(); ++s) {
      const std::size_t a = rng() % pool.size();
      if (a + 1 < pool.size() && rng() % 2 == 0) std::swap(pool[a], pool[a + 1]);
    }
    for (Frame f : pool) {
      switch (rng() % 24) {
        case 0: continue;                                                                  // lost
        case 1: f.data[rng() % 8] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;  // bit flip
        case 2: f.len = static_cast<std::uint8_t>(rng() % 12); break;                      // length (incl. > 8)
        case 3:
          if (f.len > 0) f.data[f.len - 1] = static_cast<std::uint8_t>(rng());
          break;                                                  // tail
        case 4: f.id = static_cast<std::uint32_t>(rng()); break;  // any id, incl. > 29 bits
        case 5: f.id &= ~0x7Fu; break;                            // anonymous
        case 6: now += kTransferTimeoutUs + rng() % 1000; break;  // timeout
        case 7:
          f.id = fuzz::id_for(fuzz::kTypes[rng() % 8], 3, static_cast<std::uint8_t>(rng() % 128),
                              static_cast<std::uint8_t>(rng() % 128));
          break;  // other accepted id
        case 8: f.len = 0; break;
        default: break;
      }
      now += rng() % 300;
      ASSERT_TRUE(monitor.feed(f, now));
      ASSERT_TRUE(node.feed(f, now));
      ++frames;
      if (rng() % 50 == 0) {  // duplicate
        ASSERT_TRUE(monitor.feed(f, now));
        ASSERT_TRUE(node.feed(f, now));
        ++frames;
      }
    }
    if (rng() % 10 == 0) {
      monitor.receiver().release_stale(now);
      node.receiver().release_stale(now);
    }
    ASSERT_TRUE(monitor.check());
    ASSERT_TRUE(node.check());
  }
  const RxCounters& c = monitor.receiver().counters();
  EXPECT_EQ(c.frames, frames);
  // The damage reaches every drop reason but the slot limit (few concurrent sources).
  EXPECT_GT(c.transfers_completed, 0u);
  EXPECT_GT(c.missing_tail, 0u);
  EXPECT_GT(c.bad_length, 0u);
  EXPECT_GT(c.anonymous, 0u);
  EXPECT_GT(c.bad_header, 0u);
  EXPECT_GT(c.unknown_type, 0u);
  EXPECT_GT(c.missing_start, 0u);
  EXPECT_GT(c.wrong_toggle, 0u);
  EXPECT_GT(c.unexpected_transfer_id, 0u);
  EXPECT_GT(c.timeout, 0u);
  EXPECT_GT(c.oversize, 0u);
  EXPECT_GT(c.bad_crc, 0u);
  EXPECT_GT(c.transfers_abandoned, 0u);
  EXPECT_GT(node.receiver().counters().not_for_us, 0u);
}

}  // namespace
}  // namespace hil::can
