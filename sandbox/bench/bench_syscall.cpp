// bench_syscall: what a system call and a clock read cost here, the figures behind the
// sandbox's lockstep choice (~40 us each inside user-mode Linux, well under 1 us on a host).
// Not a test: run it and read the numbers, on the host or in the sandbox:
//   build/bin/bench_syscall
//   sandbox/run-in-vcan-sandbox -- build/bin/bench_syscall
// (the sandbox preloads the TSC clock, so there "clock_gettime (libc)" is that clock and
// "clock_gettime (syscall)" the kernel's).
#include <benchmark/benchmark.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <ctime>

namespace {

void BM_GetppidSyscall(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(::syscall(SYS_getppid));
}
BENCHMARK(BM_GetppidSyscall)->Name("getppid (syscall)");

void BM_ClockGettimeLibc(benchmark::State& state) {
  timespec ts{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(clock_gettime(CLOCK_MONOTONIC, &ts));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ClockGettimeLibc)->Name("clock_gettime MONOTONIC (libc)");

void BM_ClockGettimeSyscall(benchmark::State& state) {
  timespec ts{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(::syscall(SYS_clock_gettime, CLOCK_MONOTONIC, &ts));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ClockGettimeSyscall)->Name("clock_gettime MONOTONIC (syscall)");

}  // namespace

BENCHMARK_MAIN();
