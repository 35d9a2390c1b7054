// syscall(SYS_gettid) answered from a per-thread cache, for every process that links hil_dds.
//
// Why: Debian's libfastrtps 2.9 is built without NDEBUG, so the debug checks of its reliable
// reader (WriterProxy::get_thread_id, inside assert()) make about 8 gettid system calls for
// every sample received: 64 per lockstep SIL tick, half of all the run's system calls. A
// system call costs ~1 us on this VM and ~40 us inside the user-mode-Linux sandbox (the CAN
// bridge). A thread's id never changes, so the kernel is asked once per thread (and again in
// the child of a fork, whose one thread has an id of its own).
//
// How: this definition of `syscall` is in the executable, which the dynamic linker searches
// before libc; every other system call number goes on to libc's `syscall` unchanged. The
// object is pulled into an executable by Participant (keep_thread_id_cache()).
#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>

#include "hil/dds/dds.hpp"

namespace {

using SyscallFn = long (*)(long, ...);

thread_local long cached_tid = 0;
std::atomic<SyscallFn> libc_syscall{nullptr};

SyscallFn next_syscall() {
  SyscallFn f = libc_syscall.load(std::memory_order_acquire);
  if (f == nullptr) {
    f = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
    libc_syscall.store(f, std::memory_order_release);
  }
  return f;
}

// The child of a fork runs on a copy of the forking thread, with the child's own id.
const int atfork_registered = pthread_atfork(nullptr, nullptr, [] { cached_tid = 0; });

}  // namespace

extern "C" long syscall(long number, ...) {
  // The kernel's system call ABI takes at most six arguments; a caller passes as many as its
  // call needs and the rest are never read by the kernel.
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  if (number == SYS_gettid) {
    if (cached_tid == 0) cached_tid = next_syscall()(SYS_gettid);
    return cached_tid;
  }
  return next_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace hil::dds {
int keep_thread_id_cache() { return atfork_registered; }
}  // namespace hil::dds
