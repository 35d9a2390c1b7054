// Receiver: reassembly and each drop reason on its own.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "test_util.hpp"

namespace hil::can {
namespace {

RawCommand six() {
  RawCommand c;
  c.count = 6;
  for (int i = 0; i < 6; ++i) c.cmd[i] = static_cast<std::int16_t>(1000 * (i + 1));
  return c;
}

TxFrames frames_of(const RawCommand& c, std::uint8_t source = 10, std::uint8_t tid = 3) {
  TxFrames f;
  EXPECT_EQ(encode_frames(c, make_header<RawCommand>(8, source, tid), f), TxResult::kOk);
  return f;
}

TxFrames status_frames(std::uint8_t source, std::uint8_t tid) {  // 14 bytes: 3 frames
  EscStatus s;
  s.error_count = source;
  s.esc_index = static_cast<std::uint8_t>(source % 32);
  TxFrames f;
  EXPECT_EQ(encode_frames(s, make_header<EscStatus>(16, source, tid), f), TxResult::kOk);
  EXPECT_EQ(f.count, 3u);
  return f;
}

void expect_consistent(const RxCounters& c) {
  EXPECT_EQ(c.frames, c.frames_accepted + c.dropped());
  EXPECT_LE(c.transfers_completed, c.frames_accepted);
}

TEST(Receiver, ConfigRejects) {
  Receiver rx;
  EXPECT_TRUE(rx.add_type<RawCommand>());
  EXPECT_FALSE(rx.add_type<RawCommand>());  // duplicate
  EXPECT_FALSE(rx.add_type({TransferKind::kMessage, 1, 0, static_cast<std::uint16_t>(kMaxPayloadBytes + 1)}));
  EXPECT_FALSE(rx.add_type({TransferKind::kRequest, 256, 0, 0}));
  EXPECT_TRUE(rx.add_type({TransferKind::kRequest, 1, 0, 0}));
  EXPECT_TRUE(rx.add_type({TransferKind::kResponse, 1, 0, 0}));  // same id, other kind
  for (std::uint16_t id = 100; rx.add_type({TransferKind::kMessage, id, 0, 8}); ++id) {
  }
  EXPECT_FALSE(rx.add_type({TransferKind::kMessage, 999, 0, 8}));  // table full
}

TEST(Receiver, InterleavedSourcesAllComplete) {
  Receiver rx = test::make_full_receiver();
  std::vector<TxFrames> txs;
  for (std::uint8_t src = 1; src <= 30; ++src) txs.push_back(status_frames(src, static_cast<std::uint8_t>(src % 32)));
  Transfer t;
  int completed = 0;
  std::uint64_t now = 10;
  for (std::size_t k = 0; k < 3; ++k) {
    for (const TxFrames& f : txs) {
      const RxResult r = rx.accept(f.frames[k], now++, t);
      if (k < 2) {
        EXPECT_EQ(r, RxResult::kFrameAccepted);
      } else {
        ASSERT_EQ(r, RxResult::kTransferComplete);
        EscStatus s;
        ASSERT_TRUE(decode(t.payload_view(), s));
        EXPECT_EQ(s.error_count, t.source_node_id);
        ++completed;
      }
    }
  }
  EXPECT_EQ(completed, 30);
  EXPECT_EQ(rx.slots_in_use(), 0u);
  EXPECT_EQ(rx.counters().dropped(), 0u);
  expect_consistent(rx.counters());
}

TEST(Receiver, DropReasonsAreCountedSeparately) {
  Receiver rx = test::make_full_receiver(/*local_node_id=*/10);
  Transfer t;
  std::uint64_t now = 1'000'000;
  const TxFrames good = frames_of(six());

  Frame f{};
  f.id = good.frames[0].id;
  f.len = 0;
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kMissingTail);
  f.len = 9;
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kBadLength);

  f = good.frames[0];
  f.id &= ~0x7Fu;  // source 0
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kAnonymous);

  f = Frame{};
  f.len = 1;
  f.data[0] = 0xC0;
  f.id = make_service_can_id(16, 1, true, 10, 0);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kBadHeader);
  f.id = make_service_can_id(16, 1, true, 0, 5);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kBadHeader);
  f.id = make_service_can_id(16, 1, true, 11, 5);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kNotForUs);
  f.id = make_service_can_id(16, 1, true, 10, 5);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kTransferComplete);
  EXPECT_EQ(t.kind, TransferKind::kRequest);
  EXPECT_EQ(t.destination_node_id, 10);
  f.id = make_service_can_id(16, 2, true, 10, 5);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kUnknownType);
  f.id = make_message_can_id(16, 1032, 5);
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kUnknownType);

  // Missing start: the second frame alone.
  EXPECT_EQ(rx.accept(good.frames[1], now, t), RxResult::kMissingStart);

  // SOT with toggle 1.
  f = good.frames[0];
  f.data[7] |= 0x20;
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kWrongToggle);

  // Wrong toggle on the continuation; the transfer survives and completes with the right frame.
  EXPECT_EQ(rx.accept(good.frames[0], now, t), RxResult::kFrameAccepted);
  f = good.frames[1];
  f.data[f.len - 1] &= ~0x20;
  EXPECT_EQ(rx.accept(f, now + 1, t), RxResult::kWrongToggle);
  f = good.frames[1];
  f.data[f.len - 1] = static_cast<std::uint8_t>((f.data[f.len - 1] & ~0x1F) | 4);
  EXPECT_EQ(rx.accept(f, now + 2, t), RxResult::kUnexpectedTransferId);
  EXPECT_EQ(rx.accept(good.frames[1], now + 3, t), RxResult::kTransferComplete);

  // Bad CRC.
  EXPECT_EQ(rx.accept(good.frames[0], now, t), RxResult::kFrameAccepted);
  f = good.frames[1];
  f.data[0] ^= 0x01;
  EXPECT_EQ(rx.accept(f, now + 1, t), RxResult::kBadCrc);
  EXPECT_EQ(rx.slots_in_use(), 0u);

  // Timeout: more than 2 s between the frames of one transfer.
  EXPECT_EQ(rx.accept(good.frames[0], now, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(good.frames[1], now + kTransferTimeoutUs + 1, t), RxResult::kTimeout);
  EXPECT_EQ(rx.slots_in_use(), 0u);
  // Exactly 2 s is still in time.
  EXPECT_EQ(rx.accept(good.frames[0], now, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(good.frames[1], now + kTransferTimeoutUs, t), RxResult::kTransferComplete);

  // Short first frame: SOT without EOT and no room for CRC + data.
  f = good.frames[0];
  f.len = 3;
  f.data[2] = 0x83;
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kShortFirstFrame);

  // Oversize: NodeStatus allows 7 bytes; a 2-frame NodeStatus carries more.
  std::vector<std::uint8_t> eight(8, 0x55);
  TxFrames big;
  ASSERT_EQ(build_frames(make_header<NodeStatus>(16, 20, 1), eight, big), TxResult::kOk);
  ASSERT_EQ(big.count, 2u);
  EXPECT_EQ(rx.accept(big.frames[0], now, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(big.frames[1], now, t), RxResult::kOversize);
  // ...and a single frame over the type maximum (GetNodeInfo request must be empty).
  f = Frame{};
  f.id = make_service_can_id(16, 1, true, 10, 5);
  f.len = 3;
  f.data[2] = 0xC0;
  EXPECT_EQ(rx.accept(f, now, t), RxResult::kOversize);

  const RxCounters& c = rx.counters();
  EXPECT_EQ(c.missing_tail, 1u);
  EXPECT_EQ(c.bad_length, 1u);
  EXPECT_EQ(c.anonymous, 1u);
  EXPECT_EQ(c.bad_header, 2u);
  EXPECT_EQ(c.not_for_us, 1u);
  EXPECT_EQ(c.unknown_type, 2u);
  EXPECT_EQ(c.missing_start, 1u);
  EXPECT_EQ(c.wrong_toggle, 2u);
  EXPECT_EQ(c.unexpected_transfer_id, 1u);
  EXPECT_EQ(c.bad_crc, 1u);
  EXPECT_EQ(c.timeout, 1u);
  EXPECT_EQ(c.short_first_frame, 1u);
  EXPECT_EQ(c.oversize, 2u);
  EXPECT_EQ(c.no_free_slot, 0u);
  EXPECT_EQ(c.transfers_completed, 3u);
  expect_consistent(c);
  for (std::size_t r = 2; r < kRxResultCount; ++r) {
    EXPECT_STRNE(to_string(static_cast<RxResult>(r)), "?");
  }
  // Sound frames for someone else (anonymous, another node's service, types not handled)
  // are ignored, everything else that was dropped is a reception error.
  EXPECT_EQ(c.ignored(), 4u);
  EXPECT_EQ(c.errors(), 13u);
  EXPECT_EQ(c.errors() + c.ignored(), c.dropped());
  std::uint64_t by_result = 0;
  for (std::size_t r = 0; r < kRxResultCount; ++r) {
    if (is_receive_error(static_cast<RxResult>(r))) by_result += c.of(static_cast<RxResult>(r));
  }
  EXPECT_EQ(by_result, c.errors());
  EXPECT_FALSE(is_receive_error(RxResult::kTransferComplete));
  EXPECT_FALSE(is_receive_error(RxResult::kFrameAccepted));
  EXPECT_FALSE(is_receive_error(RxResult::kNotForUs));
  EXPECT_TRUE(is_receive_error(RxResult::kBadCrc));
  EXPECT_TRUE(is_receive_error(RxResult::kMissingStart));
}

TEST(Receiver, NoFreeSlotThenStaleReuse) {
  Receiver rx = test::make_full_receiver();
  Transfer t;
  const std::uint64_t now = 5'000'000;
  for (std::uint8_t src = 1; src <= Receiver::kSlotCount; ++src) {
    ASSERT_EQ(rx.accept(status_frames(src, 0).frames[0], now, t), RxResult::kFrameAccepted);
  }
  EXPECT_EQ(rx.slots_in_use(), Receiver::kSlotCount);
  const TxFrames late = status_frames(100, 0);
  EXPECT_EQ(rx.accept(late.frames[0], now + 1, t), RxResult::kNoFreeSlot);
  // Single frames never need a slot.
  TxFrames ns;
  ASSERT_EQ(encode_frames(NodeStatus{}, make_header<NodeStatus>(16, 100, 0), ns), TxResult::kOk);
  EXPECT_EQ(rx.accept(ns.frames[0], now + 1, t), RxResult::kTransferComplete);
  // After 2 s the stale slots are reused (counted as abandoned).
  EXPECT_EQ(rx.accept(late.frames[0], now + kTransferTimeoutUs + 1, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.counters().transfers_abandoned, 1u);
  rx.release_stale(now + kTransferTimeoutUs + 2);
  EXPECT_EQ(rx.slots_in_use(), 1u);
  EXPECT_EQ(rx.counters().transfers_abandoned, Receiver::kSlotCount);
  EXPECT_EQ(rx.counters().no_free_slot, 1u);
  expect_consistent(rx.counters());
}

TEST(Receiver, NewStartAbandonsTransferInProgress) {
  Receiver rx = test::make_full_receiver();
  Transfer t;
  const TxFrames a = frames_of(six(), 10, 3);
  const TxFrames b = frames_of(six(), 10, 4);
  EXPECT_EQ(rx.accept(a.frames[0], 1, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(b.frames[0], 2, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(a.frames[1], 3, t), RxResult::kUnexpectedTransferId);
  EXPECT_EQ(rx.accept(b.frames[1], 4, t), RxResult::kTransferComplete);
  EXPECT_EQ(t.transfer_id, 4);
  EXPECT_EQ(t.timestamp_us, 2u);
  EXPECT_EQ(rx.counters().transfers_abandoned, 1u);
}

TEST(Receiver, OnlyLocalServicesWhenNodeIdSet) {
  Receiver rx = test::make_full_receiver(42);
  Transfer t;
  TxFrames req;
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(30, 10, 1, 42), req), TxResult::kOk);
  EXPECT_EQ(rx.accept(req.frames[0], 1, t), RxResult::kTransferComplete);
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(30, 10, 1, 43), req), TxResult::kOk);
  EXPECT_EQ(rx.accept(req.frames[0], 2, t), RxResult::kNotForUs);
  // Messages are for everyone.
  EXPECT_EQ(test::feed(rx, frames_of(six()).view(), 3, t), RxResult::kTransferComplete);
}

TEST(Receiver, SameSourceDifferentTypesInParallel) {
  Receiver rx = test::make_full_receiver();
  Transfer t;
  const TxFrames raw = frames_of(six(), 7, 1);
  const TxFrames st = status_frames(7, 1);
  EXPECT_EQ(rx.accept(raw.frames[0], 1, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(st.frames[0], 2, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(st.frames[1], 3, t), RxResult::kFrameAccepted);
  EXPECT_EQ(rx.accept(raw.frames[1], 4, t), RxResult::kTransferComplete);
  EXPECT_EQ(t.data_type_id, RawCommand::kDataTypeId);
  EXPECT_EQ(rx.accept(st.frames[2], 5, t), RxResult::kTransferComplete);
  EXPECT_EQ(t.data_type_id, EscStatus::kDataTypeId);
}

}  // namespace
}  // namespace hil::can
