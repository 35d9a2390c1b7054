// The TSC clock (linked in, so it interposes libc's clock_gettime here as LD_PRELOAD does in
// the sandbox) against the kernel's clock read by a raw system call.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <sys/syscall.h>
#include <sys/time.h>
#include <unistd.h>
#include <chrono>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

namespace {

std::int64_t ns(const timespec& ts) { return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec; }

std::int64_t kernel_ns(clockid_t clock) {
  timespec ts{};
  syscall(SYS_clock_gettime, clock, &ts);
  return ns(ts);
}

std::int64_t lib_ns(clockid_t clock) {
  timespec ts{};
  EXPECT_EQ(clock_gettime(clock, &ts), 0);
  return ns(ts);
}

TEST(UmlClock, InterposesLibcClockGettime) {
  Dl_info info{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&clock_gettime), &info), 0);
  EXPECT_NE(std::string(info.dli_fname).find("libhil_uml_clock"), std::string::npos) << info.dli_fname;
}

TEST(UmlClock, FollowsTheKernelClockWithin100us) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  std::int64_t worst_ns = 0;
  int reads = 0;
  while (std::chrono::steady_clock::now() < until) {
    for (clockid_t c : {CLOCK_MONOTONIC, CLOCK_REALTIME}) {
      const std::int64_t before = kernel_ns(c);
      const std::int64_t ours = lib_ns(c);
      const std::int64_t after = kernel_ns(c);
      // Outside [before, after] by how much (0 when inside).
      worst_ns = std::max({worst_ns, before - ours, ours - after});
      ++reads;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_GT(reads, 100);
  EXPECT_LT(worst_ns, 100'000) << "worst deviation from the kernel clock, ns";
}

// A reading taken after another thread's (ordered by a mutex) is never earlier than it, and
// neither is a thread's next reading (the TSC of another CPU, or a re-anchoring in another
// thread, must not take the clock back). Counts the hand-overs between threads, so that the
// test is known to have compared across them.
TEST(UmlClock, MonotonicNeverGoesBackAcrossThreads) {
  constexpr int kThreads = 4, kReads = 50'000;
  std::mutex m;
  std::int64_t last_ns = 0;
  int last_thread = -1, handovers = 0, backwards_across = 0, backwards_within = 0;
  std::int64_t worst_ns = 0;
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) {
    threads.emplace_back([&, k] {
      for (int i = 0; i < kReads; ++i) {
        {
          std::lock_guard lock(m);
          const std::int64_t t = lib_ns(CLOCK_MONOTONIC);
          if (t < last_ns) {
            ++(last_thread == k ? backwards_within : backwards_across);
            worst_ns = std::max(worst_ns, last_ns - t);
          }
          handovers += last_thread != k && last_thread >= 0;
          last_ns = std::max(last_ns, t);
          last_thread = k;
        }
        if (i % 64 == 0) std::this_thread::yield();  // lets the others take the lock
      }
    });
  }
  for (auto& t : threads) t.join();
  std::printf("measure: %d readings, %d hand-overs between threads\n", kThreads * kReads, handovers);
  EXPECT_GT(handovers, 100) << "the threads hardly interleaved: nothing was compared across them";
  EXPECT_EQ(backwards_across, 0) << "worst step back " << worst_ns << " ns";
  EXPECT_EQ(backwards_within, 0) << "worst step back " << worst_ns << " ns";
}

TEST(UmlClock, GettimeofdayAndOtherClocks) {
  timeval tv{};
  ASSERT_EQ(gettimeofday(&tv, nullptr), 0);
  const std::int64_t real_us = kernel_ns(CLOCK_REALTIME) / 1000;
  EXPECT_LT(std::abs(tv.tv_sec * 1'000'000LL + tv.tv_usec - real_us), 1000);
  // Clock ids it does not handle reach the kernel unchanged.
  timespec ts{};
  EXPECT_EQ(clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts), 0);
  EXPECT_EQ(clock_gettime(clockid_t(12345), &ts), -1);
}

}  // namespace
