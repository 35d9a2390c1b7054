// The reference vectors of docs/dronecan.md ("Wire format and reference vectors") and the
// header layouts.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util.hpp"

namespace hil::can {
namespace {

using test::bytes_of;

RawCommand raw(std::initializer_list<std::int16_t> values) {
  RawCommand c;
  for (const std::int16_t v : values) c.cmd[c.count++] = v;
  return c;
}

TEST(DesignVectors, RawCommandFourSingleFrame) {
  TxFrames frames;
  ASSERT_EQ(encode_frames(raw({1000, 2000, 3000, 4000}), make_header<RawCommand>(8, 10, 3), frames), TxResult::kOk);
  ASSERT_EQ(frames.count, 1u);
  EXPECT_EQ(frames.frames[0].id, 0x0804060Au);
  EXPECT_EQ(bytes_of(frames.frames[0]), (std::vector<std::uint8_t>{0xE8, 0x0F, 0x40, 0x7B, 0x82, 0xE8, 0x0F, 0xC3}));
}

TEST(DesignVectors, RawCommandSixTwoFrames) {
  const RawCommand cmd = raw({1000, 2000, 3000, 4000, 5000, 6000});
  const auto payload = encode(cmd);
  ASSERT_EQ(payload.size, 11u);  // 6 * 14 bits = 84 bits
  EXPECT_EQ(transfer_crc(RawCommand::kSignature, payload.view()), 0xEB8Au);

  TxFrames frames;
  ASSERT_EQ(build_frames(make_header<RawCommand>(8, 10, 3), payload.view(), frames), TxResult::kOk);
  ASSERT_EQ(frames.count, 2u);
  EXPECT_EQ(frames.frames[0].id, 0x0804060Au);
  EXPECT_EQ(frames.frames[1].id, 0x0804060Au);
  EXPECT_EQ(bytes_of(frames.frames[0]), (std::vector<std::uint8_t>{0x8A, 0xEB, 0xE8, 0x0F, 0x40, 0x7B, 0x82, 0x83}));
  EXPECT_EQ(bytes_of(frames.frames[1]), (std::vector<std::uint8_t>{0xE8, 0x0F, 0x88, 0x4D, 0xC1, 0x70, 0x63}));

  // And back.
  Receiver rx = test::make_full_receiver();
  Transfer t;
  EXPECT_EQ(rx.accept(frames.frames[0], 100, t), RxResult::kFrameAccepted);
  ASSERT_EQ(rx.accept(frames.frames[1], 200, t), RxResult::kTransferComplete);
  EXPECT_EQ(t.kind, TransferKind::kMessage);
  EXPECT_EQ(t.data_type_id, 1030);
  EXPECT_EQ(t.source_node_id, 10);
  EXPECT_EQ(t.priority, 8);
  EXPECT_EQ(t.transfer_id, 3);
  EXPECT_EQ(t.timestamp_us, 100u);
  RawCommand back;
  ASSERT_TRUE(decode(t.payload_view(), back));
  EXPECT_EQ(back.count, 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(back.cmd[i], cmd.cmd[i]);
}

TEST(CanId, MessageLayout) {
  EXPECT_EQ(make_message_can_id(8, 1030, 10), 0x0804060Au);
  const CanIdFields f = parse_can_id(0x0804060Au);
  EXPECT_EQ(f.kind, TransferKind::kMessage);
  EXPECT_EQ(f.priority, 8);
  EXPECT_EQ(f.data_type_id, 1030);
  EXPECT_EQ(f.source_node_id, 10);
  EXPECT_EQ(f.destination_node_id, 0);
  EXPECT_EQ(make_message_can_id(31, 0xFFFF, 127), 0x1FFFFF7Fu);
}

TEST(CanId, ServiceLayout) {
  // GetNodeInfo request from 10 to 42, priority 30: 30<<24 | 1<<16 | 1<<15 | 42<<8 | 1<<7 | 10.
  const std::uint32_t id = make_service_can_id(30, 1, true, 42, 10);
  EXPECT_EQ(id, (30u << 24) | (1u << 16) | (1u << 15) | (42u << 8) | 0x80u | 10u);
  CanIdFields f = parse_can_id(id);
  EXPECT_EQ(f.kind, TransferKind::kRequest);
  EXPECT_EQ(f.priority, 30);
  EXPECT_EQ(f.data_type_id, 1);
  EXPECT_EQ(f.destination_node_id, 42);
  EXPECT_EQ(f.source_node_id, 10);
  f = parse_can_id(make_service_can_id(30, 1, false, 10, 42));
  EXPECT_EQ(f.kind, TransferKind::kResponse);
  EXPECT_EQ(f.destination_node_id, 10);
  EXPECT_EQ(f.source_node_id, 42);
}

TEST(CanId, TailByte) {
  EXPECT_EQ(make_tail_byte(true, true, false, 3), 0xC3);
  EXPECT_EQ(make_tail_byte(true, false, false, 3), 0x83);
  EXPECT_EQ(make_tail_byte(false, true, true, 3), 0x63);
  EXPECT_EQ(make_tail_byte(false, false, true, 31), 0x3F);
  EXPECT_EQ(make_tail_byte(true, true, false, 35), 0xC3);  // transfer id modulo 32
  EXPECT_TRUE(tail_start_of_transfer(0x83));
  EXPECT_FALSE(tail_end_of_transfer(0x83));
  EXPECT_TRUE(tail_toggle(0x63));
  EXPECT_EQ(tail_transfer_id(0x7F), 31);
  EXPECT_EQ(next_transfer_id(31), 0);
}

TEST(Transmit, ToggleAlternatesAndLengths) {
  GetNodeInfoResponse r;
  r.hardware_version.certificate_of_authenticity_length = 255;
  r.set_name(std::string(80, 'x'));
  TxFrames frames;
  ASSERT_EQ(encode_frames(r, make_header<GetNodeInfoResponse>(kPriorityLow, 42, 7, 10), frames), TxResult::kOk);
  ASSERT_EQ(frames.count, kMaxFramesPerTransfer);  // 376 + 2 bytes = 54 frames of 7
  EXPECT_EQ(frames.count, 54u);
  for (std::size_t i = 0; i < frames.count; ++i) {
    const Frame& f = frames.frames[i];
    const std::uint8_t tail = f.data[f.len - 1];
    EXPECT_EQ(tail_start_of_transfer(tail), i == 0);
    EXPECT_EQ(tail_end_of_transfer(tail), i + 1 == frames.count);
    EXPECT_EQ(tail_toggle(tail), i % 2 == 1);
    EXPECT_EQ(tail_transfer_id(tail), 7);
    EXPECT_EQ(f.len, 8);
  }
}

TEST(Transmit, EmptyPayloadIsOneTailByte) {
  TxFrames frames;
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(kPriorityLow, 10, 5, 42), frames), TxResult::kOk);
  ASSERT_EQ(frames.count, 1u);
  EXPECT_EQ(frames.frames[0].len, 1);
  EXPECT_EQ(frames.frames[0].data[0], 0xC5);
}

TEST(Transmit, RejectsBadHeaders) {
  TxFrames frames;
  const auto p = encode(NodeStatus{});
  TransferHeader h = make_header<NodeStatus>(16, 0, 0);
  EXPECT_EQ(build_frames(h, p.view(), frames), TxResult::kBadNodeId);
  h.source_node_id = 128;
  EXPECT_EQ(build_frames(h, p.view(), frames), TxResult::kBadNodeId);
  h.source_node_id = 1;
  h.priority = 32;
  EXPECT_EQ(build_frames(h, p.view(), frames), TxResult::kBadPriority);
  h = make_header<GetNodeInfoRequest>(16, 1, 0, 0);
  EXPECT_EQ(build_frames(h, {}, frames), TxResult::kBadNodeId);
  h.destination_node_id = 2;
  h.data_type_id = 256;
  EXPECT_EQ(build_frames(h, {}, frames), TxResult::kBadDataTypeId);
  std::vector<std::uint8_t> big(kMaxPayloadBytes + 1);
  EXPECT_EQ(build_frames(make_header<NodeStatus>(16, 1, 0), big, frames), TxResult::kPayloadTooLarge);
  EXPECT_EQ(frames.count, 0u);
}

}  // namespace
}  // namespace hil::can
