// bench_run_log [RECORDS] [DIR]: write, read, summary, CSV export and resync-scan speed of
// the run log, with VehicleState-sized samples. Not a test: run by hand, read the numbers.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "VehicleStatePubSubTypes.h"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/csv_export.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/logs/summary.hpp"

namespace {

using namespace hil::logs;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void report(const char* what, std::uint64_t items, std::uint64_t bytes, double s) {
  std::printf("%-28s %9.3f s  %12.0f records/s  %8.1f MB/s\n", what, s, static_cast<double>(items) / s,
              static_cast<double>(bytes) / s / 1e6);
}

// Sorted in place; printed as p50/p99/p99.99/max.
void print_latency(const char* what, std::vector<std::uint32_t>& ns) {
  const std::size_t n = ns.size();
  std::sort(ns.begin(), ns.end());
  std::printf("  %s: p50 %u ns, p99 %u ns, p99.99 %u ns, max %u ns\n", what, ns[n / 2], ns[n / 100 * 99],
              ns[static_cast<std::size_t>(static_cast<double>(n) * 0.9999)], ns.back());
}

std::uint32_t ns_since(Clock::time_point c0) {
  return static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - c0).count());
}

// n records as fast as write() takes them, with each write()'s latency; then the same timing
// around nothing. Returns the file's size.
std::uint64_t bench_write(const std::string& path, std::uint32_t n, const std::string& type_name,
                          const std::vector<std::uint8_t>& sample) {
  std::vector<std::uint32_t> latency_ns(n);
  const auto t0 = Clock::now();
  {
    RunLogWriter w;  // defaults: 100 ms / 64 KiB flushes, background flusher
    w.open(path, "bench", OpenMode::kOverwrite);
    const auto id = w.add_topic("vehicle_state", type_name, "");
    for (std::uint32_t k = 0; k < n; ++k) {
      const auto c0 = Clock::now();
      w.write(id, monotonic_now_ns(), 1'000'000LL * k, k, sample);
      latency_ns[k] = ns_since(c0);
    }
    w.close();
  }
  const double write_s = seconds_since(t0);
  const std::uint64_t file_bytes = std::filesystem::file_size(path);
  report("write (incl. close)", n, file_bytes, write_s);
  print_latency("write() latency", latency_ns);
  // The same timing around nothing: what preemption alone costs on this host.
  std::vector<std::uint32_t> baseline_ns(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const auto c0 = Clock::now();
    baseline_ns[k] = ns_since(c0);
  }
  print_latency("baseline (empty timing)", baseline_ns);
  std::printf("  %.1f bytes/record on disk\n", static_cast<double>(file_bytes) / n);
  return file_bytes;
}

// Paced like a recorder (5 kHz for 2 s): the flusher runs every 100 ms beside it.
void bench_paced_write(const std::string& path, const std::string& type_name, const std::vector<std::uint8_t>& sample) {
  constexpr std::uint32_t kPaced = 10'000;
  std::vector<std::uint32_t> paced_ns(kPaced);
  RunLogWriter w;
  w.open(path + ".paced", "paced", OpenMode::kOverwrite);
  const auto id = w.add_topic("vehicle_state", type_name, "");
  auto next = Clock::now();
  for (std::uint32_t k = 0; k < kPaced; ++k) {
    next += std::chrono::microseconds(200);
    std::this_thread::sleep_until(next);
    const auto c0 = Clock::now();
    w.write(id, monotonic_now_ns(), 1'000'000LL * k, k, sample);
    paced_ns[k] = ns_since(c0);
  }
  w.close();
  std::sort(paced_ns.begin(), paced_ns.end());
  std::printf("  paced 5 kHz write() latency: p50 %u ns, p99 %u ns, p99.9 %u ns, max %u ns\n", paced_ns[kPaced / 2],
              paced_ns[kPaced / 100 * 99], paced_ns[kPaced / 1000 * 999], paced_ns.back());
  std::filesystem::remove(path + ".paced");
}

// The readers over the written file: next(), the summary and the CSV export.
void bench_read(const std::string& path, std::uint32_t n, std::uint64_t file_bytes) {
  auto t0 = Clock::now();
  std::uint64_t records = 0;
  {
    RunLogReader r;
    r.open(path);
    Record rec;
    while (r.next(rec)) ++records;
  }
  report("read (next(), CRC checked)", records, file_bytes, seconds_since(t0));

  t0 = Clock::now();
  const LogSummary s = summarize_run_log(path);
  report("summary", s.read.records, file_bytes, seconds_since(t0));

  t0 = Clock::now();
  {
    std::ofstream null_out("/dev/null");
    const ExportPlan plan = plan_export(path, "vehicle_state", ExportFormat::kCsv);
    write_export(plan, null_out);
  }
  report("CSV export (2 passes)", n, file_bytes, seconds_since(t0));
}

// Resynchronisation: the scanner's speed over garbage.
void bench_resync(const std::string& path) {
  std::vector<std::uint8_t> garbage(64u << 20);
  std::mt19937_64 rng(1);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  std::copy(kFileMagic.begin(), kFileMagic.end(), garbage.begin());
  garbage[8] = kVersionMajor;  // a run log whose header and records are all damaged
  garbage[9] = garbage[10] = garbage[11] = 0;
  const std::string garbage_path = path + ".garbage";
  {
    std::ofstream out(garbage_path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(garbage.data()), static_cast<std::streamsize>(garbage.size()));
  }
  const auto t0 = Clock::now();
  {
    RunLogReader r;
    r.open(garbage_path);
    Record rec;
    while (r.next(rec)) {
    }
    report("resync scan of 64 MiB garbage", 0, garbage.size(), seconds_since(t0));
  }
  std::filesystem::remove(garbage_path);
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint32_t n = argc > 1 ? static_cast<std::uint32_t>(std::strtoul(argv[1], nullptr, 10)) : 1'000'000;
  const std::filesystem::path dir = argc > 2 ? std::filesystem::path(argv[2]) : std::filesystem::temp_directory_path();
  const std::string path = (dir / ("bench_run_log_" + std::to_string(::getpid()) + ".hillog")).string();

  hil::msg::VehicleStatePubSubType type;
  hil::msg::VehicleState m;
  m.p_W_m({1.0, 2.0, 3.0});
  m.q_WB({1.0, 0.0, 0.0, 0.0});
  const std::vector<std::uint8_t> sample = serialize_sample(type, m);
  std::printf("%u VehicleState records of %zu sample bytes, file %s\n", n, sample.size(), path.c_str());

  const std::uint64_t file_bytes = bench_write(path, n, type.getName(), sample);
  bench_paced_write(path, type.getName(), sample);
  bench_read(path, n, file_bytes);
  bench_resync(path);
  std::filesystem::remove(path);
  return 0;
}
