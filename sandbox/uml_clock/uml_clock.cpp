// libhil_uml_clock.so: clock_gettime and gettimeofday from the CPU's time-stamp counter, for
// processes inside the user-mode-Linux vcan sandbox.
//
// Why: UML has no working vDSO, so every clock read is a real system call, and a system call in
// UML costs ~40 us (measured on the Debian 12 UML kernel). Fast DDS reads the clock several hundred times per control tick;
// those reads were most of the sandbox's system calls. Here a read is rdtsc plus a multiply,
// re-anchored on the kernel's clock every 20 ms (sooner while the rate estimate is young),
// so the error stays within the drift of the TSC rate estimate over that interval (about a
// microsecond once the estimate has a second of baseline). CLOCK_MONOTONIC never goes backwards (clamped to the last value
// returned); other clock ids go to the kernel. Requires an invariant TSC (constant_tsc + nonstop_tsc); the sandbox script
// preloads this only when the host CPU has both flags.
//
// Lockstep runs do not depend on wall time, so this changes speed, never results.
#include <x86intrin.h>

#include <sys/syscall.h>
#include <sys/time.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <ctime>

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kMaxResyncNs = 20'000'000;   // re-anchor on the kernel clock at least every 20 ms
constexpr std::int64_t kMinBaselineNs = 2'000'000;  // kernel reads until the rate has a 2 ms baseline
constexpr std::int64_t kMaxReadNs = 200'000;        // a kernel read bracketed wider than this was preempted

std::int64_t kernel_ns(clockid_t clock) {
  timespec ts{};
  syscall(SYS_clock_gettime, clock, &ts);
  return ts.tv_sec * kNsPerS + ts.tv_nsec;
}

struct Anchor {
  std::uint64_t tsc = 0;
  std::int64_t monotonic_ns = 0;
  std::int64_t realtime_minus_monotonic_ns = 0;
  double ns_per_tick = 0;      // 0: not calibrated yet
  std::int64_t resync_ns = 0;  // extrapolate this far from the anchor, then re-anchor
};

// One writer at a time (the thread that wins `writer`), readers retry on a changed sequence.
Anchor first_anchor;  // the first good anchor: the rate's baseline
Anchor anchor;        // guarded by `sequence` (odd while being written)
std::atomic<std::uint32_t> sequence{0};
std::atomic<bool> writer{false};
std::atomic<std::int64_t> last_monotonic_ns{0};

Anchor read_anchor() {
  for (;;) {
    const std::uint32_t s = sequence.load(std::memory_order_acquire);
    if (s & 1u) continue;
    Anchor a = anchor;
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sequence.load(std::memory_order_relaxed) == s) return a;
  }
}

void publish(const Anchor& a) {
  sequence.fetch_add(1, std::memory_order_acq_rel);
  anchor = a;
  sequence.fetch_add(1, std::memory_order_release);
}

// A TSC reading paired with the kernel's monotonic time, bracketed by two kernel reads. In UML
// another process may run between any two system calls; a pair taken across that is off by
// the whole preemption (milliseconds), so a wide bracket is refused and the old anchor kept.
void reanchor(Anchor a) {
  const std::int64_t m0 = kernel_ns(CLOCK_MONOTONIC);
  const std::uint64_t t = __rdtsc();
  const std::int64_t m1 = kernel_ns(CLOCK_MONOTONIC);
  const std::int64_t r = kernel_ns(CLOCK_REALTIME);
  const std::int64_t m2 = kernel_ns(CLOCK_MONOTONIC);
  if (m1 - m0 > kMaxReadNs) {
    a.resync_ns = 0;  // try again at the next read
    publish(a);
    return;
  }
  a.tsc = t;
  a.monotonic_ns = m0 + (m1 - m0) / 2;
  if (m2 - m1 <= kMaxReadNs || first_anchor.tsc == 0) a.realtime_minus_monotonic_ns = r - (m1 + (m2 - m1) / 2);
  if (first_anchor.tsc == 0) first_anchor = a;
  // The rate over the whole history: the bracket's uncertainty shrinks with the baseline.
  const std::int64_t baseline_ns = a.monotonic_ns - first_anchor.monotonic_ns;
  if (baseline_ns >= kMinBaselineNs && a.tsc > first_anchor.tsc) {
    a.ns_per_tick = double(baseline_ns) / double(a.tsc - first_anchor.tsc);
    a.resync_ns = std::min(kMaxResyncNs, baseline_ns / 10);
  } else {
    a.ns_per_tick = 0;
    a.resync_ns = 0;
  }
  publish(a);
}

// False while uncalibrated: the caller asks the kernel.
bool tsc_now(bool realtime, std::int64_t& out_ns) {
  Anchor a = read_anchor();
  std::uint64_t t = __rdtsc();
  const bool stale = a.ns_per_tick == 0 || t < a.tsc || double(t - a.tsc) * a.ns_per_tick > double(a.resync_ns);
  if (stale) {
    bool expected = false;
    if (writer.compare_exchange_strong(expected, true, std::memory_order_acquire)) {
      reanchor(a);
      writer.store(false, std::memory_order_release);
      a = read_anchor();
      t = __rdtsc();
    }
    if (a.ns_per_tick == 0 || t < a.tsc) return false;
  }
  const std::int64_t v_mono = a.monotonic_ns + std::int64_t(double(t - a.tsc) * a.ns_per_tick);
  if (realtime) {
    out_ns = v_mono + a.realtime_minus_monotonic_ns;
    return true;
  }
  std::int64_t v = v_mono;
  std::int64_t last = last_monotonic_ns.load(std::memory_order_relaxed);
  while (v > last && !last_monotonic_ns.compare_exchange_weak(last, v, std::memory_order_relaxed)) {
  }
  out_ns = v > last ? v : last;
  return true;
}

}  // namespace

extern "C" int clock_gettime(clockid_t clock, timespec* ts) {
  std::int64_t ns = 0;
  if ((clock != CLOCK_MONOTONIC && clock != CLOCK_REALTIME) || !tsc_now(clock == CLOCK_REALTIME, ns))
    return int(syscall(SYS_clock_gettime, clock, ts));
  ts->tv_sec = ns / kNsPerS;
  ts->tv_nsec = ns % kNsPerS;
  return 0;
}

extern "C" int gettimeofday(timeval* tv, void* /*tz, obsolete*/) {  // glibc: tv is nonnull
  std::int64_t ns = 0;
  if (!tsc_now(true, ns)) return int(syscall(SYS_gettimeofday, tv, nullptr));
  tv->tv_sec = ns / kNsPerS;
  tv->tv_usec = (ns % kNsPerS) / 1000;
  return 0;
}
