// Small measurement helpers shared by the node processes (CPU per cycle, percentiles).
#pragma once

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace hil::dds {

// CPU time of the calling thread [s]: what a cycle costs, whatever else the machine does.
// Each read is a system call (CLOCK_THREAD_CPUTIME_ID has no vDSO path; about 1.2 us on this
// VM, against 25 ns for CLOCK_MONOTONIC), so the nodes read it on one cycle in
// kCpuSampleEvery and give the mean and p99 over those.
inline constexpr std::uint64_t kCpuSampleEvery = 8;
inline bool cpu_sampled(std::uint64_t cycle) { return cycle % kCpuSampleEvery == 0; }
inline double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The q-quantile (0..1) of v by nearest rank; 0 for an empty vector.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace hil::dds
