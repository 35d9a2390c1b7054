// Real DDS between real processes on the loopback-only profile.
#include <gtest/gtest.h>
#include <dlfcn.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <thread>
#include <vector>

#include "RotorCommandPubSubTypes.h"
#include "VehicleStatePubSubTypes.h"
#include "hil/dds/dds.hpp"
#include "hil/dds/latency.hpp"

using namespace std::chrono_literals;
using hil::dds::Delivery;

namespace {
// Each test process gets its own domain so parallel tests never cross-talk.
uint32_t test_domain() { return 100 + static_cast<uint32_t>(getpid() % 40); }  // 100-139; other tests use 140-199

}  // namespace

// thread_id_cache.cpp answers syscall(SYS_gettid) from a cache: it must still be the kernel's
// id (glibc's gettid() asks the kernel directly) in every thread and in a forked child, and
// every other system call must go through with its result and errno.
TEST(Dds, CachedThreadIdIsTheKernelsInEveryThreadAndAfterFork) {
  EXPECT_EQ(syscall(SYS_gettid), gettid());
  EXPECT_EQ(syscall(SYS_gettid), gettid());
  long in_thread = 0, kernel_in_thread = 0;
  std::thread([&] {
    in_thread = syscall(SYS_gettid);
    kernel_in_thread = gettid();
  }).join();
  EXPECT_EQ(in_thread, kernel_in_thread);
  EXPECT_NE(in_thread, gettid());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(syscall(SYS_gettid) == gettid() ? 0 : 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(syscall(SYS_getpid), getpid());
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  // And it is the `syscall` that the libraries (libfastrtps) get: the executable's.
  Dl_info resolved{}, here{};
  ASSERT_NE(dladdr(dlsym(RTLD_DEFAULT, "syscall"), &resolved), 0);
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&hil::dds::keep_thread_id_cache), &here), 0);
  EXPECT_EQ(resolved.dli_fbase, here.dli_fbase) << resolved.dli_fname;
}

TEST(Dds, ParticipantRefusesBadDomain) { EXPECT_THROW(hil::dds::Participant(300, "x"), hil::dds::Error); }

// A child process answers every measurement; the parent measures the round trip.
TEST(Dds, CrossProcessRoundTrip) {
  const hil::dds::RoundTrip r = hil::dds::measure_round_trip(test_domain(), 300);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.rtt_us.size(), 299u);
  std::cout << "DDS round trip p50 " << r.rtt_us[r.rtt_us.size() / 2] << " us, p99 " << r.rtt_us[r.rtt_us.size() * 99 / 100]
            << " us\n";
}
