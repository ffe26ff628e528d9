// A writer that is SIGKILLed mid-run must leave a file that H5Reader opens, holding exactly the
// rows up to its last flush(). The writer runs in a fork()ed child that kills itself at a
// deterministic point, so the test does not depend on timing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <chrono>
#include <thread>

#include "drivebench/record/async_recorder.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

constexpr std::size_t kChunk = 50;

double volts(std::size_t r) { return 0.5 * double(r) - 1.0 / 7.0; }

int add_tables(H5Writer& w) {
  return w.add_table({"drive0/measurements",
                      {{"seq", FieldType::UInt64, "", "step"}, {"vdc", FieldType::Float64, "V", "dc link"}},
                      {}});
}

void append_row(H5Writer& w, int t, std::size_t r) {
  const Cell row[] = {u64(r), f64(volts(r))};
  w.append(t, row);
}

/// Child: writes `total` rows, flushing every `flush_every`, then SIGKILLs itself. Never returns.
[[noreturn]] void write_and_die(const std::string& path, bool swmr, std::size_t total,
                                std::size_t flush_every) {
  try {
    H5Writer w(path, {{"config", "x: 1\n"}}, {.chunk_rows = kChunk, .deflate_level = 4, .swmr = swmr});
    const int t = add_tables(w);
    w.start();
    for (std::size_t r = 0; r < total; ++r) {
      append_row(w, t, r);
      if ((r + 1) % flush_every == 0) w.flush();
    }
    raise(SIGKILL);  // while `w` is alive: its destructor must not get to close the file
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child failed: %s\n", e.what());
    _exit(3);
  }
  _exit(4);  // unreachable
}

void expect_killed(pid_t pid) {
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
}

void expect_prefix(const H5Reader& r, std::size_t rows) {
  ASSERT_EQ(r.rows("drive0/measurements"), rows);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  const auto vdc = r.read_f64("drive0/measurements", "vdc");
  ASSERT_EQ(seq.size(), rows);
  ASSERT_EQ(vdc.size(), rows);
  for (std::size_t i = 0; i < rows; ++i) {
    ASSERT_EQ(seq[i], i);
    ASSERT_EQ(vdc[i], volts(i));
  }
  EXPECT_EQ(r.file_attribute("config"), "x: 1\n");
}

// 7 flushes every 73 rows (not chunk-aligned, so flushes leave partial chunks that later writes
// complete), then 30 more rows (< one chunk) that are still in memory when the process dies.
constexpr std::size_t kFlushEvery = 73;
constexpr std::size_t kTotal = 7 * kFlushEvery + 30;

TEST(H5Crash, SigkilledSwmrWriterKeepsEveryRowUpToLastFlush) {
  test::ScratchDir dir;
  const std::string path = dir.file("killed_swmr.h5");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) write_and_die(path, true, kTotal, kFlushEvery);
  expect_killed(pid);
  H5Reader r(path);
  EXPECT_TRUE(r.swmr());
  EXPECT_TRUE(r.recovery_note().empty()) << r.recovery_note();
  expect_prefix(r, 7 * kFlushEvery);
}

TEST(H5Crash, SigkilledNonSwmrWriterIsRecoveredThroughH5clearOnACopy) {
  test::ScratchDir dir;
  const std::string path = dir.file("killed_plain.h5");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) write_and_die(path, false, kTotal, kFlushEvery);
  expect_killed(pid);
  const auto size_before = std::filesystem::file_size(path);
  H5Reader r(path);
  EXPECT_NE(r.recovery_note().find("h5clear -s --increment"), std::string::npos) << r.recovery_note();
  expect_prefix(r, 7 * kFlushEvery);
  EXPECT_EQ(std::filesystem::file_size(path), size_before);  // the original is untouched
}

// A reader opened while the SWMR writer is alive sees each flush without reopening.
TEST(H5Crash, ReaderFollowsALiveSwmrWriter) {
  test::ScratchDir dir;
  const std::string path = dir.file("live.h5");
  int to_child[2], to_parent[2];
  ASSERT_EQ(pipe(to_child), 0);
  ASSERT_EQ(pipe(to_parent), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(to_child[1]);
    close(to_parent[0]);
    char c = 0;
    try {
      H5Writer w(path, {{"config", "x: 1\n"}}, {.chunk_rows = kChunk, .deflate_level = 1, .swmr = true});
      const int t = add_tables(w);
      w.start();
      for (std::size_t r = 0; r < 120; ++r) append_row(w, t, r);
      w.flush();
      if (write(to_parent[1], "a", 1) != 1 || read(to_child[0], &c, 1) != 1) _exit(5);
      for (std::size_t r = 120; r < 300; ++r) append_row(w, t, r);
      w.flush();
      if (write(to_parent[1], "b", 1) != 1 || read(to_child[0], &c, 1) != 1) _exit(5);
      raise(SIGKILL);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child failed: %s\n", e.what());
      _exit(3);
    }
    _exit(4);
  }
  // Only the child's ends stay open there, so a dead child makes read() return 0, not hang.
  close(to_child[0]);
  close(to_parent[1]);
  char c = 0;
  ASSERT_EQ(read(to_parent[0], &c, 1), 1);
  {
    H5Reader r(path);
    expect_prefix(r, 120);
    ASSERT_EQ(write(to_child[1], "1", 1), 1);
    ASSERT_EQ(read(to_parent[0], &c, 1), 1);
    expect_prefix(r, 300);
  }
  ASSERT_EQ(write(to_child[1], "2", 1), 1);
  expect_killed(pid);
  close(to_child[1]);
  close(to_parent[0]);
}

// The AsyncRecorder flushes by itself: a live reader eventually sees every pushed row without
// any flush() call, and those rows survive the SIGKILL that follows.
TEST(H5Crash, AsyncRecorderPeriodicFlushSurvivesSigkill) {
  test::ScratchDir dir;
  const std::string path = dir.file("async_killed.h5");
  constexpr std::size_t kRows = 333;  // < one chunk: only the periodic flush can write them
  int to_parent[2];
  ASSERT_EQ(pipe(to_parent), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(to_parent[0]);
    try {
      H5Writer w(path, {{"config", "x: 1\n"}}, {.chunk_rows = 1000, .swmr = true});
      const int t = add_tables(w);
      AsyncRecorder rec(std::move(w), 1024, std::chrono::milliseconds(10));
      for (std::size_t r = 0; r < kRows; ++r) {
        const Cell row[] = {u64(r), f64(volts(r))};
        if (!rec.push(t, row)) _exit(6);
      }
      if (write(to_parent[1], "p", 1) != 1) _exit(5);
      for (;;) pause();  // killed by the parent
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child failed: %s\n", e.what());
      _exit(3);
    }
  }
  close(to_parent[1]);
  char c = 0;
  ASSERT_EQ(read(to_parent[0], &c, 1), 1);
  close(to_parent[0]);
  {
    H5Reader r(path);
    // Liveness, not timing: wait (up to a generous 20 s) for the recorder's own flush.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (r.rows("drive0/measurements") < kRows && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(r.rows("drive0/measurements"), kRows);
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  expect_killed(pid);
  H5Reader after(path);
  expect_prefix(after, kRows);
}

}  // namespace
}  // namespace drivebench::record
