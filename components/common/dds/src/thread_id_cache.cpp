// Debian 12's libfastrtps 2.9.1 is built without NDEBUG, so its asserts run,
// and WriterProxy compares the owner of its mutex with syscall(__NR_gettid)
// in almost every method (SHOULD_DEBUG_LINUX in WriterProxy.cpp). Measured
// with perf in the composed lockstep loop: about 110 gettid system calls per
// control step, and a system call is expensive on this project's VM. This
// file defines syscall() for every drivebench process: gettid is answered
// from a per-thread cache, everything else goes to the C library unchanged.
// The executable's definition wins the symbol lookup over libc's, so
// libfastrtps's calls come here (ThreadIdCache.* in dds_tests checks that).
// docs/fastdds-findings.md has the numbers.

#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdlib>
#include <string_view>

#include "drivebench/dds/thread_id_cache.hpp"

namespace {

using SyscallFn = long (*)(long, ...);

// Resolved once at load time; the lazy path covers a call from another
// constructor that runs first. No function-local static: its guard may wait
// with syscall(SYS_futex) and would re-enter here.
std::atomic<SyscallFn> libc_syscall{nullptr};

SyscallFn next_syscall() {
  SyscallFn f = libc_syscall.load(std::memory_order_acquire);
  if (f == nullptr) {
    f = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
    libc_syscall.store(f, std::memory_order_release);
  }
  return f;
}

// 0 = not asked yet in this thread. Zero-initialised thread-local storage, no guard.
thread_local pid_t cached_tid = 0;

// DRIVEBENCH_GETTID_SYSCALL=1 in the environment turns the cache off (every
// gettid goes to the kernel), to measure what it saves with the same build.
bool cache_off = false;

// A forked child runs on a copy of the forking thread under a new id.
void forget_tid_in_child() { cached_tid = 0; }

__attribute__((constructor)) void install_thread_id_cache() {
  next_syscall();
  const char* off = std::getenv("DRIVEBENCH_GETTID_SYSCALL");
  cache_off = off != nullptr && std::string_view(off) == "1";
  pthread_atfork(nullptr, nullptr, forget_tid_in_child);
}

}  // namespace

extern "C" long syscall(long number, ...) noexcept {
  if (number == SYS_gettid && !cache_off) {
    if (cached_tid == 0) cached_tid = gettid();  // glibc's gettid() traps itself, never comes back here
    return cached_tid;
  }
  // The kernel takes at most six arguments, all in registers; reading six
  // is what glibc's own syscall() does whatever the caller passed.
  va_list ap;
  va_start(ap, number);
  long a1 = va_arg(ap, long), a2 = va_arg(ap, long), a3 = va_arg(ap, long);
  long a4 = va_arg(ap, long), a5 = va_arg(ap, long), a6 = va_arg(ap, long);
  va_end(ap);
  return next_syscall()(number, a1, a2, a3, a4, a5, a6);
}

namespace drivebench::dds {

bool thread_id_cache_active() {
  return !cache_off && reinterpret_cast<void*>(dlsym(RTLD_DEFAULT, "syscall")) == reinterpret_cast<void*>(&::syscall);
}

}  // namespace drivebench::dds
