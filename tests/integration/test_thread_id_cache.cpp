// drivebench's syscall() (components/common/dds/src/thread_id_cache.cpp)
// answers gettid from a per-thread cache for Fast DDS's debug asserts. A wrong
// answer would trip those asserts (abort), so every way a thread id can change
// is checked against the kernel.
#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>
#include <vector>

#include "drivebench/dds/thread_id_cache.hpp"

namespace {

long cached_gettid() { return syscall(SYS_gettid); }

TEST(ThreadIdCache, IsTheSyscallEveryLibraryInTheProcessCalls) {
  EXPECT_TRUE(drivebench::dds::thread_id_cache_active());
}

TEST(ThreadIdCache, EveryThreadGetsItsOwnKernelId) {
  EXPECT_EQ(cached_gettid(), gettid());
  EXPECT_EQ(cached_gettid(), gettid());  // second call: from the cache
  std::vector<long> seen(8), kernel(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < seen.size(); ++i)
    threads.emplace_back([&, i] {
      cached_gettid();
      seen[i] = cached_gettid();
      kernel[i] = gettid();
    });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i], kernel[i]) << "thread " << i;
    EXPECT_NE(seen[i], gettid()) << "thread " << i << " reported the main thread's id";
  }
}

TEST(ThreadIdCache, AForkedChildSeesItsOwnId) {
  const long parent = cached_gettid();  // fills the cache of this thread before the fork
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child's only thread is a copy of this one, under the child's pid.
    const long id = syscall(SYS_gettid);
    _exit(id == getpid() && id != parent ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the forked child got its parent's cached thread id";
}

TEST(ThreadIdCache, OtherCallsReachTheKernelWithTheirArgumentsAndErrno) {
  EXPECT_EQ(syscall(SYS_getpid), getpid());
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  int fds[2] = {-1, -1};
  ASSERT_EQ(syscall(SYS_pipe2, fds, 0), 0);
  const char msg[] = "drive";
  EXPECT_EQ(syscall(SYS_write, fds[1], msg, sizeof msg), static_cast<long>(sizeof msg));
  char back[sizeof msg] = {};
  EXPECT_EQ(syscall(SYS_read, fds[0], back, sizeof back), static_cast<long>(sizeof msg));
  EXPECT_STREQ(back, msg);
  close(fds[0]);
  close(fds[1]);
}

}  // namespace
