// bench_receiver: frames/s through Receiver::accept, the CAN receive path of the bridge and
// of every virtual ESC (Google Benchmark; not a test, run by hand and read the numbers).
//   SingleFrame  NodeStatus from six nodes (one frame each: the single-frame branch)
//   EscStatus    esc.Status from six ESCs, their 3-frame transfers interleaved frame by frame
//                as on the bus (first frame, continuation and last-frame branches, CRC)
//   Ignored      frames of a type the receiver does not take (the early drop)
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "hil/can/codec.hpp"

namespace {

using namespace hil::can;

constexpr int kNodes = 6;
constexpr int kTransferIds = 32;

Receiver make_bridge_receiver() {
  Receiver rx(0);
  rx.add_type<EscStatus>();
  rx.add_type<EscStatusExtended>();
  rx.add_type<NodeStatus>();
  return rx;
}

template <typename T>
void append_frames(const T& value, std::uint8_t node, std::uint8_t tid, std::vector<std::vector<Frame>>& per_node) {
  TxFrames tx;
  if (encode_frames(value, make_header<T>(kPriorityMedium, node, tid), tx) != TxResult::kOk) std::abort();
  for (std::size_t i = 0; i < tx.count; ++i) per_node[node - 1].push_back(tx.frames[i]);
}

// The frames of kTransferIds rounds of `make(node, tid)` from nodes 1..6, in bus order: the
// nodes' frames of one round interleaved, one frame of each node in turn.
template <typename T, typename Make>
std::vector<Frame> bus_order(Make make) {
  std::vector<Frame> bus;
  for (int tid = 0; tid < kTransferIds; ++tid) {
    std::vector<std::vector<Frame>> per_node(kNodes);
    for (int node = 1; node <= kNodes; ++node) {
      append_frames<T>(make(node, tid), static_cast<std::uint8_t>(node), static_cast<std::uint8_t>(tid), per_node);
    }
    for (std::size_t k = 0; k < per_node[0].size(); ++k) {
      for (const auto& frames : per_node) bus.push_back(frames[k]);
    }
  }
  return bus;
}

void run(benchmark::State& state, const std::vector<Frame>& bus, std::uint64_t expected_transfers_per_pass) {
  Receiver rx = make_bridge_receiver();
  Transfer out;
  std::uint64_t t_us = 0, completed = 0;
  for (auto _ : state) {
    for (const Frame& f : bus) {
      completed += rx.accept(f, t_us++, out) == RxResult::kTransferComplete ? 1 : 0;
      benchmark::DoNotOptimize(out.payload_size);
    }
  }
  if (completed != expected_transfers_per_pass * static_cast<std::uint64_t>(state.iterations())) {
    state.SkipWithError("the receiver did not complete every transfer");
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(bus.size()));
  state.counters["frames"] = static_cast<double>(bus.size());
}

void SingleFrame(benchmark::State& state) {
  const auto bus = bus_order<NodeStatus>([](int node, int tid) {
    NodeStatus s;
    s.uptime_sec = static_cast<std::uint32_t>(tid);
    s.vendor_specific_status_code = static_cast<std::uint16_t>(node);
    return s;
  });
  run(state, bus, kNodes * kTransferIds);
}

void EscStatusTransfers(benchmark::State& state) {
  const auto bus = bus_order<EscStatus>([](int node, int tid) {
    EscStatus s;
    s.voltage_v = 16.0f;
    s.current_a = 4.0f + static_cast<float>(tid);
    s.temperature_k = 300.0f;
    s.rpm = 5000 + 10 * tid;
    s.power_rating_pct = 40;
    s.esc_index = static_cast<std::uint8_t>(node - 1);
    return s;
  });
  run(state, bus, kNodes * kTransferIds);
}

void Ignored(benchmark::State& state) {
  const auto bus = bus_order<RawCommand>([](int, int tid) {
    RawCommand c;
    c.count = 6;
    for (std::size_t i = 0; i < c.count; ++i) c.cmd[i] = static_cast<std::int16_t>(1000 + tid);
    return c;
  });
  run(state, bus, 0);
}

}  // namespace

BENCHMARK(SingleFrame);
BENCHMARK(EscStatusTransfers)->Name("EscStatus");
BENCHMARK(Ignored);
BENCHMARK_MAIN();
