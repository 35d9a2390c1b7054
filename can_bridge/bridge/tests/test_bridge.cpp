// The bridge and six virtual ESCs on an in-process "bus": commands out, telemetry back,
// offline detection, foreign traffic, and the bus budget of the default configuration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "hil/can/bridge.hpp"
#include "hil/can/bus_monitor.hpp"
#include "hil/can/frame_recorder.hpp"
#include "hil/can/priorities.hpp"
#include "hil/virtual_esc/virtual_esc.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil;
using namespace hil::can;

namespace {

using hil::core::testing::tilt_hex_rotor;

std::vector<std::uint8_t> esc_ids() {
  std::vector<std::uint8_t> ids;
  for (std::uint8_t i = 0; i < 6; ++i) ids.push_back(static_cast<std::uint8_t>(20 + i));
  return ids;
}

struct Rig {
  Bridge bridge;
  std::vector<VirtualEsc> escs;
  std::vector<bool> silent;
  BusMonitor monitor{10, esc_ids()};  // every frame on the in-process bus
  std::vector<Frame> bus;             // ... in bus order

  explicit Rig(bool raw = false) : bridge(config(raw)) {
    core::MotorConfig m;
    m.noise_std_at_max_speed_radps = 0.0;
    for (std::uint8_t i = 0; i < 6; ++i) {
      VirtualEscConfig c;
      c.node_id = static_cast<std::uint8_t>(20 + i);
      c.esc_index = i;
      escs.emplace_back(tilt_hex_rotor(), m, c, i + 1);
      silent.push_back(false);
    }
  }
  static BridgeConfig config(bool raw) {
    BridgeConfig c;
    for (std::uint8_t i = 0; i < 6; ++i) c.esc_node_ids.push_back(static_cast<std::uint8_t>(20 + i));
    c.raw_command = raw;
    c.max_speed_radps.assign(6, 691.69);
    return c;
  }
  // Frames of the bridge onto the bus: every ESC hears them.
  void from_bridge(const TxFrames& frames, std::uint64_t t_us) {
    for (const Frame& f : frames.view()) {
      monitor.on_frame(f, true);
      bus.push_back(f);
      for (auto& e : escs) e.on_frame(f, t_us);
    }
  }
  void from_escs(std::uint64_t t_us) {
    for (std::size_t i = 0; i < escs.size(); ++i) {
      if (!silent[i]) {
        for (const Frame& f : escs[i].outgoing()) {
          monitor.on_frame(f, false);
          bus.push_back(f);
          bridge.on_frame(f, t_us);
        }
      }
      escs[i].clear_outgoing();
    }
  }
  // Discovery, as hil-can-bridge does it: a GetNodeInfo request to every ESC.
  void discover() {
    for (std::size_t i = 0; i < escs.size(); ++i) {
      TxFrames req;
      bridge.request_node_info(i, req);
      from_bridge(req, 0);
    }
    from_escs(0);
  }
  // One 2 ms lockstep tick at time t_us: command, time sync, the bridge's NodeStatus when
  // due, ESC replies.
  void tick(const std::vector<double>& w, std::uint64_t t_us) {
    TxFrames cmd, sync, ns;
    bridge.command(w, cmd);
    bridge.time_sync(t_us + 2000, sync);
    if (bridge.node_status_due(t_us)) bridge.node_status(t_us, static_cast<std::uint32_t>(t_us / 1'000'000), ns);
    from_bridge(cmd, t_us);
    from_bridge(sync, t_us);
    from_bridge(ns, t_us);
    from_escs(t_us + 2000);
    bridge.update(t_us + 2000);
  }
};

}  // namespace

TEST(Bridge, TelemetryFollowsTheCommandedSpeeds) {
  Rig rig;
  const std::vector<double> w = {300, 350, 400, 450, 500, 550};
  for (std::uint64_t t = 0; t < 200'000; t += 2000) rig.tick(w, t);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(rig.bridge.rotor(i).omega_radps, w[i], 0.7) << i;  // 10-bit steps, rpm integer
    EXPECT_TRUE(rig.bridge.rotor(i).online);
    EXPECT_EQ(rig.bridge.rotor(i).failure_flags, 0u);
  }
  EXPECT_TRUE(rig.bridge.every_esc_reported(19));
  EXPECT_EQ(rig.bridge.rx_counters().dropped(), 0u);
}

namespace {

// RawCommand decoded by hand from the DroneCAN spec, independently of the codec: frames joined
// by their tail bytes (SOT 0x80, EOT 0x40), the multi-frame CRC-16-CCITT-FALSE over the data
// type signature (LSB first) and the payload checked, then int14 values read MSB-first, each
// little-endian with its top 6 bits in the second byte. Empty when no complete transfer.
std::vector<int> raw_command_by_hand(const std::vector<Frame>& bus) {
  constexpr std::uint64_t kRawCommandSignature = 0x217F5C87D7EC951Dull;  // DSDL 1030
  std::vector<std::uint8_t> transfer, last;
  for (const Frame& f : bus) {
    if (((f.id >> 8) & 0xFFFFu) != 1030u || (f.id & 0x80u) != 0 || f.len == 0) continue;
    const std::uint8_t tail = f.data[f.len - 1];
    if (tail & 0x80u) transfer.clear();
    transfer.insert(transfer.end(), f.data, f.data + f.len - 1);
    if ((tail & 0xC0u) == 0xC0u) last = transfer;             // a single frame: no CRC
    if ((tail & 0xC0u) == 0x40u && transfer.size() >= 2) {  // the end of a multi-frame transfer
      std::uint16_t crc = 0xFFFF;
      auto add = [&crc](std::uint8_t byte) {
        crc = static_cast<std::uint16_t>(crc ^ (byte << 8));
        for (int b = 0; b < 8; ++b) crc = static_cast<std::uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
      };
      for (int i = 0; i < 8; ++i) add(static_cast<std::uint8_t>(kRawCommandSignature >> (8 * i)));
      for (std::size_t i = 2; i < transfer.size(); ++i) add(transfer[i]);
      EXPECT_EQ(crc, transfer[0] | (transfer[1] << 8)) << "transfer CRC";
      last.assign(transfer.begin() + 2, transfer.end());
    }
  }
  std::vector<int> values;
  std::size_t bit = 0;
  auto bits = [&](int n) {
    int v = 0;
    for (int i = 0; i < n; ++i, ++bit) v = (v << 1) | ((last[bit / 8] >> (7 - bit % 8)) & 1);
    return v;
  };
  while (bit + 14 <= 8 * last.size()) {  // tail array: as many int14 as the payload holds
    const int low = bits(8), high = bits(6);
    const int v = low | (high << 8);
    values.push_back(v >= 8192 ? v - 16384 : v);
  }
  return values;
}

}  // namespace

TEST(Bridge, RawCommandDecodedByHandMatchesTheReferenceVector) {
  // DESIGN's vector: RawCommand [1000 .. 6000] from node 10, priority 8, transfer id 3.
  std::vector<Frame> bus(2);
  const std::uint8_t f0[] = {0x8A, 0xEB, 0xE8, 0x0F, 0x40, 0x7B, 0x82, 0x83};
  const std::uint8_t f1[] = {0xE8, 0x0F, 0x88, 0x4D, 0xC1, 0x70, 0x63};
  bus[0].id = bus[1].id = 0x0804060A;
  bus[0].len = 8;
  bus[1].len = 7;
  std::copy(std::begin(f0), std::end(f0), bus[0].data);
  std::copy(std::begin(f1), std::end(f1), bus[1].data);
  EXPECT_EQ(raw_command_by_hand(bus), (std::vector<int>{1000, 2000, 3000, 4000, 5000, 6000}));
}

// The DSDL: RawCommand is normalised into [-8192, 8191]; the ESC maps 0..8191 to 0..100 % of
// its speed range, here the Tilt-Hex's 691.69 rad/s (airframes/tilt-hex.yaml). The int14s on
// the wire, computed by hand as round(w / 691.69 * 8191), clamped at 8191; then each ESC's
// speed follows its value.
TEST(Bridge, RawCommandScalesToTheSpeedRange) {
  ASSERT_EQ(tilt_hex_rotor().max_speed_radps, 691.69);
  Rig rig(true);
  const std::vector<double> w = {150.0, 300.0, 500.0, 691.69, 900.0, 0.0};
  const std::vector<int> on_wire = {1776, 3553, 5921, 8191, 8191, 0};  // 1776.30, 3552.60, 5921.005, 8191, 10657.8
  for (std::uint64_t t = 0; t < 100'000; t += 2000) rig.tick(w, t);
  EXPECT_EQ(raw_command_by_hand(rig.bus), on_wire);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(rig.bridge.rotor(i).omega_radps, on_wire[i] / 8191.0 * 691.69, 1.0) << i;
}

TEST(Bridge, AnEscSilentFor300msIsOffline) {
  Rig rig;
  const std::vector<double> w(6, 400.0);
  for (std::uint64_t t = 0; t < 100'000; t += 2000) rig.tick(w, t);
  rig.silent[4] = true;
  for (std::uint64_t t = 100'000; t < 390'000; t += 2000) rig.tick(w, t);
  EXPECT_TRUE(rig.bridge.rotor(4).online);  // 290 ms silent
  for (std::uint64_t t = 390'000; t < 420'000; t += 2000) rig.tick(w, t);
  EXPECT_FALSE(rig.bridge.rotor(4).online);
  EXPECT_TRUE(rig.bridge.rotor(3).online);
}

TEST(Bridge, FailureFlagsReachTheTelemetry) {
  Rig rig;
  const std::vector<double> w(6, 400.0);
  for (std::uint64_t t = 0; t < 100'000; t += 2000) rig.tick(w, t);
  rig.escs[0].motor().fail();
  for (std::uint64_t t = 100'000; t < 250'000; t += 2000) rig.tick(w, t);
  EXPECT_TRUE(rig.bridge.rotor(0).failure_flags & esc_flags::kMotorFailed);
  EXPECT_LT(rig.bridge.rotor(0).omega_radps, 400.0 * 0.7);
}

TEST(Bridge, ForeignNodesAreCountedAndIgnored) {
  Rig rig;
  Frame f;
  f.id = (16u << 24) | (1034u << 8) | 99u;  // a Status from node 99: not ours
  f.len = 1;
  f.data[0] = 0xC0;
  rig.bridge.on_frame(f, 0);
  EXPECT_EQ(rig.bridge.stats().foreign_frames, 1u);
  EXPECT_FALSE(rig.bridge.rotor(0).seen);
}

// DroneCAN spec 4.1: a transfer id counts per transfer descriptor, whose destination node is
// part of it: the first GetNodeInfo request to each ESC has transfer id 0, the second 1.
TEST(Bridge, CountsGetNodeInfoTransferIdsPerDestination) {
  Rig rig;
  for (int round = 0; round < 2; ++round) {
    for (std::size_t i = 0; i < 6; ++i) {
      TxFrames req;
      rig.bridge.request_node_info(i, req);
      ASSERT_EQ(req.count, 1u);
      const Frame& f = req.view()[0];
      EXPECT_EQ(parse_can_id(f.id).destination_node_id, 20 + i);
      EXPECT_EQ(tail_transfer_id(f.data[f.len - 1]), round) << "to node " << 20 + i;
    }
  }
}

// Any node's GetNodeInfo (a GUI tool's node list) is answered with the request's transfer id
// and priority, to the requester, with the bridge's NodeStatus, name and unique id.
TEST(Bridge, AnswersGetNodeInfoOfAnyNode) {
  BridgeConfig cfg = Rig::config(false);
  cfg.unique_id = unique_id_of("test");
  cfg.software_minor = 3;
  Bridge bridge(cfg);
  TxFrames req;
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(29, 100, 5, 10), req), TxResult::kOk);
  EXPECT_FALSE(bridge.node_info_requested());
  bridge.on_frame(req.view()[0], 0);
  ASSERT_TRUE(bridge.node_info_requested());
  EXPECT_EQ(bridge.stats().foreign_frames, 1u);
  TxFrames out;
  bridge.answer_node_info(7, out);
  EXPECT_FALSE(bridge.node_info_requested());
  Receiver tool(100);
  tool.add_type<GetNodeInfoResponse>();
  Transfer t;
  RxResult r = RxResult::kFrameAccepted;
  for (const Frame& f : out.view()) r = tool.accept(f, 0, t);
  ASSERT_EQ(r, RxResult::kTransferComplete);
  EXPECT_EQ(t.source_node_id, 10);
  EXPECT_EQ(t.destination_node_id, 100);
  EXPECT_EQ(t.transfer_id, 5);
  EXPECT_EQ(t.priority, 29);
  GetNodeInfoResponse info;
  ASSERT_TRUE(decode(t.payload_view(), info));
  EXPECT_EQ(info.name_view(), "org.hil.can_bridge");
  EXPECT_EQ(info.status.uptime_sec, 7u);
  EXPECT_EQ(info.status.mode, NodeStatus::kModeInitialization);  // not discovered yet
  EXPECT_EQ(info.software_version.minor, 3);
  EXPECT_EQ(info.hardware_version.unique_id, cfg.unique_id);
  EXPECT_NE(info.hardware_version.unique_id, (std::array<std::uint8_t, 16>{}));
  EXPECT_EQ(bridge.stats().node_info_answered, 1u);
}

// Default hexarotor configuration at 500 Hz: commands and time sync every tick, Status at
// 100 Hz, StatusExtended 10 Hz, NodeStatus 1 Hz must fit a 1 Mbit/s classic CAN bus.
TEST(Bridge, DefaultHexarotorTrafficFitsA1MbitBus) {
  Rig rig;
  const std::vector<double> w(6, 400.0);
  for (std::uint64_t t = 0; t < 2'000'000; t += 2000) rig.tick(w, t);
  const double load = rig.monitor.vehicle().load_fraction(2.0);
  std::cout << "bus load " << 100 * load << " % (" << rig.monitor.vehicle().frames() / 2.0 << " frames/s)\n";
  EXPECT_LT(load, 0.8);
  EXPECT_GT(load, 0.3);  // it is real traffic, not nothing
  EXPECT_EQ(rig.monitor.foreign_frames(), 0u);
  // Counted independently from the DSDL sizes and the rates: 1000 ticks of RPMCommand (6 x
  // int18 = 14 bytes: 3 frames) and a sync (1 frame); per ESC 201 Status (14 bytes: 3 frames;
  // at 2 ms, then on the 10 ms grid to 2 s), 20 StatusExtended (56 bits: 1 frame; at 2 ms,
  // then 100 ms on, on the grid) and 2 NodeStatus (1 frame); 2 NodeStatus of the bridge.
  const std::uint64_t frames = 1000 * (3 + 1) + 6 * (201 * 3 + 20 * 1 + 2 * 1) + 2 * 1;
  // Within one message of each kind per ESC (where an ESC's first reports fall is its own).
  EXPECT_NEAR(static_cast<double>(rig.monitor.vehicle().frames()), static_cast<double>(frames), 6 * (3 + 1 + 1));
}

// Priorities as ArduPilot and libuavcan use them (hil/can/priorities.hpp, docs/dronecan.md):
// checked on the CAN ids that actually go on the bus.
TEST(Bridge, PrioritiesFollowCommonPractice) {
  Rig rig;
  rig.discover();
  for (std::uint64_t t = 0; t < 120'000; t += 2000) rig.tick(std::vector<double>(6, 400.0), t);
  std::map<std::pair<int, int>, std::set<int>> prio;  // (kind, type) -> priorities seen
  for (const Frame& f : rig.bus) {
    const CanIdFields id = parse_can_id(f.id);
    prio[{static_cast<int>(id.kind), id.data_type_id}].insert(id.priority);
  }
  auto msg = [](int type) { return std::make_pair(static_cast<int>(TransferKind::kMessage), type); };
  EXPECT_EQ(prio[msg(RPMCommand::kDataTypeId)], std::set<int>{7});      // ArduPilot esc_raw: HIGH - 1
  EXPECT_EQ(prio[msg(GlobalTimeSync::kDataTypeId)], std::set<int>{8});  // lockstep: right after the command
  EXPECT_EQ(prio[msg(EscStatus::kDataTypeId)], std::set<int>{24});      // AP_Periph: LOW
  EXPECT_EQ(prio[msg(EscStatusExtended::kDataTypeId)], std::set<int>{24});
  EXPECT_EQ(prio[msg(NodeStatus::kDataTypeId)], std::set<int>{31});  // ArduPilot: LOWEST
  // libuavcan NodeInfoRetriever: one above the lowest; the response at the request's priority.
  EXPECT_EQ((prio[{static_cast<int>(TransferKind::kRequest), 1}]), std::set<int>{30});
  EXPECT_EQ((prio[{static_cast<int>(TransferKind::kResponse), 1}]), std::set<int>{30});
  TxFrames sync;
  rig.bridge.real_time_sync(0, sync);
  EXPECT_EQ(parse_can_id(sync.frames[0].id).priority, 1);  // libuavcan GlobalTimeSyncMaster
}

// The bridge is a node too: NodeStatus at 1 Hz on the clock it is given, health WARNING while
// an ESC that reported is offline (vendor code: bit per rotor), the mode it was set to.
TEST(Bridge, PublishesItsNodeStatusAt1Hz) {
  Rig rig;
  Receiver rx;
  rx.add_type<NodeStatus>();
  Transfer t;
  std::vector<NodeStatus> got;
  rig.discover();
  rig.bridge.set_mode(NodeStatus::kModeOperational);
  const std::vector<double> w(6, 400.0);
  for (std::uint64_t tt = 0; tt < 3'000'000; tt += 2000) {
    if (tt == 1'500'000) rig.silent[2] = true;
    rig.tick(w, tt);
  }
  for (const Frame& f : rig.bus) {
    if (parse_can_id(f.id).source_node_id != 10 || rx.accept(f, 0, t) != RxResult::kTransferComplete) continue;
    NodeStatus s;
    ASSERT_TRUE(decode(t.payload_view(), s));
    got.push_back(s);
  }
  ASSERT_EQ(got.size(), 3u);  // at 0, 1 and 2 s of the 3 s
  EXPECT_EQ(got[0].uptime_sec, 0u);
  EXPECT_EQ(got[2].uptime_sec, 2u);
  EXPECT_EQ(got[0].mode, NodeStatus::kModeOperational);
  EXPECT_EQ(got[1].health, NodeStatus::kHealthOk);
  EXPECT_EQ(got[2].health, NodeStatus::kHealthWarning);  // ESC of rotor 3 silent since 1.5 s
  EXPECT_EQ(got[2].vendor_specific_status_code, 1u << 2);
  // On a clock started again (lockstep after discovery, whose last NodeStatus just went
  // out), due one period later and every second of it: never two within 2 ms.
  rig.bridge.restart_node_status();
  EXPECT_FALSE(rig.bridge.node_status_due(0));
  EXPECT_FALSE(rig.bridge.node_status_due(999'999));
  TxFrames ns;
  rig.bridge.node_status(1'000'000, 1, ns);
  EXPECT_FALSE(rig.bridge.node_status_due(1'999'999));
  EXPECT_TRUE(rig.bridge.node_status_due(2'000'000));
}

// Lockstep: the simulation's NodeStatus carry the same transfer ids whatever number the
// wall-clock discovery sent before (it follows how long discovery took): the first is 16.
// And never an id a DroneCAN receiver drops after the last one it heard: libcanard's
// canardHandleRxFrame restarts on a forward distance above 1 from the expected id (the last
// + 1) and drops a distance of exactly 1, and a repeat of the last id is a duplicate.
TEST(Bridge, SimulationNodeStatusIdsDoNotFollowHowManyDiscoverySent) {
  for (int sent = 0; sent <= 40; ++sent) {
    Bridge bridge(Rig::config(false));
    TxFrames ns;
    for (int k = 0; k < sent; ++k) bridge.node_status(static_cast<std::uint64_t>(k) * 1'000'000, 0, ns);
    bridge.restart_node_status();
    bridge.node_status(1'000'000, 1, ns);
    ASSERT_EQ(ns.count, 1u);
    const int tid = tail_transfer_id(ns.frames[0].data[ns.frames[0].len - 1]);
    const int last = (sent - 1) & 31;
    EXPECT_EQ(tid, sent % 32 == 15 || sent % 32 == 17 ? 20 : 16) << sent << " sent before";
    const int from_expected = (tid - (last + 1)) & 31;
    EXPECT_NE(from_expected, 1) << sent;  // libcanard: a stray frame
    if (sent > 0) {
      EXPECT_NE(tid, last) << sent;
    }
  }
}

// Real time (DSDL uavcan.protocol.GlobalTimeSync): within MIN/MAX_BROADCASTING_PERIOD_MS
// (40..1100 ms), previous_transmission_timestamp_usec 0 in the first message, then the bus
// time of the previous one as its echo showed it; 0 again after a silence of 1100 ms or more.
TEST(Bridge, RealTimeSyncIsTheDsdlsTimeSync) {
  Rig rig;
  Receiver rx;
  rx.add_type<GlobalTimeSync>();
  Transfer t;
  auto value = [&](const TxFrames& f) {
    EXPECT_EQ(f.count, 1u);
    EXPECT_EQ(rx.accept(f.frames[0], 0, t), RxResult::kTransferComplete);
    GlobalTimeSync s;
    EXPECT_TRUE(decode(t.payload_view(), s));
    return s.previous_transmission_timestamp_usec;
  };
  const std::uint64_t utc0 = 1'765'000'000'000'000ull;  // bus time (CLOCK_REALTIME, us)
  ASSERT_TRUE(rig.bridge.real_time_sync_due(0));
  TxFrames a;
  rig.bridge.real_time_sync(0, a);
  EXPECT_EQ(value(a), 0u);                          // the first one
  rig.bridge.on_own_frame(a.frames[0], utc0 + 17);  // its echo
  const std::uint64_t period = BridgeConfig{}.time_sync_period_us;
  EXPECT_GE(period, 40'000u);
  EXPECT_LE(period, 1'100'000u);
  EXPECT_FALSE(rig.bridge.real_time_sync_due(period - 1));
  ASSERT_TRUE(rig.bridge.real_time_sync_due(period));
  TxFrames b;
  rig.bridge.real_time_sync(period, b);
  EXPECT_EQ(value(b), utc0 + 17);
  // An echo of another frame (or an old sync) does not count; without its echo: 0.
  rig.bridge.on_own_frame(a.frames[0], utc0 + 999);
  TxFrames c;
  rig.bridge.real_time_sync(2 * period, c);
  EXPECT_EQ(value(c), 0u);
  rig.bridge.on_own_frame(c.frames[0], utc0 + 2 * period + 5);
  TxFrames d;
  rig.bridge.real_time_sync(2 * period + 1'100'000, d);  // the previous one 1100 ms ago
  EXPECT_EQ(value(d), 0u);
}

// Vehicle traffic vs the rest of the bus (docs/dronecan.md "Bus load").
TEST(BusMonitor, TellsTheVehiclesTrafficFromForeignFrames) {
  BusMonitor m(10, esc_ids());
  auto msg_frame = [](std::uint8_t prio, std::uint16_t type, std::uint8_t src) {
    Frame f;
    f.id = make_message_can_id(prio, type, src);
    f.len = 8;
    return f;
  };
  EXPECT_TRUE(m.is_vehicle_frame(msg_frame(7, RPMCommand::kDataTypeId, 10), true));    // our echo
  EXPECT_FALSE(m.is_vehicle_frame(msg_frame(7, RPMCommand::kDataTypeId, 10), false));  // someone using our id
  EXPECT_TRUE(m.is_vehicle_frame(msg_frame(24, EscStatus::kDataTypeId, 23), false));
  EXPECT_TRUE(m.is_vehicle_frame(msg_frame(24, EscStatusExtended::kDataTypeId, 20), false));
  EXPECT_TRUE(m.is_vehicle_frame(msg_frame(31, NodeStatus::kDataTypeId, 25), false));
  EXPECT_FALSE(m.is_vehicle_frame(msg_frame(24, EscStatus::kDataTypeId, 26), false));  // not a configured ESC
  EXPECT_FALSE(m.is_vehicle_frame(msg_frame(24, 1000, 21), false));                    // not an ESC's type
  Frame rsp;
  rsp.id = make_service_can_id(30, 1, false, 10, 21);
  EXPECT_TRUE(m.is_vehicle_frame(rsp, false));
  rsp.id = make_service_can_id(30, 1, false, 11, 21);  // to someone else
  EXPECT_FALSE(m.is_vehicle_frame(rsp, false));
  rsp.id = make_service_can_id(30, RestartNodeResponse::kDataTypeId, false, 10, 21);  // a drill's esc_restart answered
  EXPECT_TRUE(m.is_vehicle_frame(rsp, false));
  rsp.id = make_service_can_id(30, ParamGetSetResponse::kDataTypeId, false, 10, 21);  // nothing the bridge asks
  EXPECT_FALSE(m.is_vehicle_frame(rsp, false));
  m.on_frame(msg_frame(7, RPMCommand::kDataTypeId, 10), true);
  m.on_frame(msg_frame(24, 1000, 99), false);
  m.on_standard_frame(8);
  EXPECT_EQ(m.bus().frames(), 3u);
  EXPECT_EQ(m.vehicle().frames(), 1u);
  EXPECT_EQ(m.foreign_frames(), 2u);
  EXPECT_EQ(m.bus().bits(), 3u * 160u);  // 8 data bytes: 157 bits + 3 interframe
  m.reset_vehicle();
  EXPECT_EQ(m.vehicle().frames(), 0u);
  EXPECT_EQ(m.bus().frames(), 3u);
  EXPECT_EQ(m.foreign_frames(), 2u);
}

// A second master and a tool on the bus: each named by its node id with what it sent, and
// the ESCs' answers to it.
TEST(BusMonitor, NamesTheOtherNodesAndWhatTheEscsAnsweredThem) {
  BusMonitor m(10, esc_ids());
  Frame f;
  f.len = 8;
  f.id = make_message_can_id(7, RPMCommand::kDataTypeId, 100);
  m.on_frame(f, false);
  f.id = make_service_can_id(30, 11, true, 22, 100);  // param.GetSet to ESC 22
  m.on_frame(f, false);
  f.id = make_service_can_id(30, 11, false, 100, 22);  // its answer
  m.on_frame(f, false);
  f.id = make_message_can_id(20, 1000, 99);
  m.on_frame(f, false);
  const auto& o = m.other_nodes();
  EXPECT_EQ(o[100].frames, 2u);
  EXPECT_EQ(o[100].command_frames, 1u);
  EXPECT_EQ(o[100].request_frames, 1u);
  EXPECT_EQ(o[100].answer_frames, 1u);
  EXPECT_EQ(o[99].frames, 1u);
  EXPECT_EQ(o[99].command_frames, 0u);
  EXPECT_EQ(o[22].frames, 0u);  // an ESC is not another node
  EXPECT_EQ(m.foreign_frames(), 4u);
}

// The run log's view of the bus: every frame once, in the order given (the socket's), stamps
// never going back, batches of at most 256; nothing lost without being counted.
TEST(FrameRecorder, KeepsBusOrderAndCountsWhatItCannotKeep) {
  FrameRecorder r(/*max_queued_batches=*/2);
  // Socket order, as on a bus: a command's echo, ESC frames, a stamp that steps back 206 ms
  // (the wall clock stepped), more frames.
  std::vector<std::uint64_t> stamps = {1000, 1000, 1003, 1010, 1010 - 206'000 + 1'000'000, 1'000'000 - 206'000, 1'000'500};
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    Frame f;
    f.id = static_cast<std::uint32_t>(k);
    f.timestamp_us = stamps[k];
    f.own = k % 2 == 0;
    r.record(f);
  }
  EXPECT_EQ(r.stamps_raised(), 1u);
  std::vector<Frame> out;
  EXPECT_FALSE(r.pop_full(out));
  r.pop_current(out);
  ASSERT_EQ(out.size(), stamps.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].id, k);  // the order it was given
    EXPECT_EQ(out[k].own, k % 2 == 0);
    if (k > 0) {
      EXPECT_GE(out[k].timestamp_us, out[k - 1].timestamp_us) << k;
    }
  }
  EXPECT_EQ(out[5].timestamp_us, out[4].timestamp_us);  // raised to the one before
  r.pop_current(out);
  EXPECT_TRUE(out.empty());
  // A babbling node: 1000 frames in one tick are 3 full batches and a partial one; with 2
  // batches queued unpublished, the frames that would complete a third are counted.
  for (std::uint32_t k = 0; k < 1000; ++k) {
    Frame f;
    f.id = k;
    f.timestamp_us = 2'000'000 + k;
    r.record(f);
  }
  EXPECT_EQ(r.full_batches(), 2u);
  EXPECT_EQ(r.frames_dropped(), 1000u - 2 * 256 - 255);
  ASSERT_TRUE(r.pop_full(out));
  ASSERT_EQ(out.size(), FrameRecorder::kBatchFrames);
  EXPECT_EQ(out.front().id, 0u);
  EXPECT_EQ(out.back().id, 255u);
  EXPECT_EQ(r.frames_recorded() + r.frames_dropped(), stamps.size() + 1000);
  // Published in time, nothing is dropped.
  FrameRecorder q(2);
  std::uint64_t published = 0;
  for (std::uint32_t k = 0; k < 5000; ++k) {
    Frame f;
    f.id = k;
    f.timestamp_us = k;
    q.record(f);
    while (q.pop_full(out)) published += out.size();
  }
  q.pop_current(out);
  published += out.size();
  EXPECT_EQ(published, 5000u);
  EXPECT_EQ(q.frames_dropped(), 0u);
}
