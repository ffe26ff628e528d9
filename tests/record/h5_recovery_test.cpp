// The recovery of a killed writer's file (record/recovery.hpp) keeps every row the writer
// flushed, and produces a file that a plain (non-SWMR) HDF5 open accepts, as h5dump, h5py
// without swmr=True, MATLAB and Octave need. The writer runs in a fork()ed child that reports
// how many rows it flushed and then SIGKILLs itself, so nothing depends on timing.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "drivebench/record/h5_reader.hpp"
#include "drivebench/record/h5_writer.hpp"
#include "drivebench/record/recovery.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

constexpr std::size_t kChunk = 4096;
// Many chunks, so that the file grows far past the end-of-allocation its superblock held when
// the writer entered SWMR mode (`h5clear -s` without --increment cuts the file back to that).
constexpr std::size_t kFlushEvery = 3 * kChunk + 17;
constexpr std::size_t kFlushes = 40;
constexpr std::size_t kUnflushed = 100;

double amps(std::size_t r) { return 0.25 * double(r) + 1.0 / 3.0; }

/// Child: writes and flushes kFlushes times, writes kUnflushed rows more, tells the parent how
/// many rows it flushed, then SIGKILLs itself. Never returns.
[[noreturn]] void write_and_die(const std::string& path, bool swmr, int report_fd) {
  try {
    H5Writer w(path, {{"config", "x: 1\n"}}, {.chunk_rows = kChunk, .deflate_level = 1, .swmr = swmr});
    const int t = w.add_table({"drive0/measurements", {{"seq", FieldType::UInt64, "", "step"}, {"ia", FieldType::Float64, "A", "phase a"}}, {}});
    w.start();
    std::size_t r = 0;
    for (std::size_t f = 0; f < kFlushes; ++f) {
      for (std::size_t i = 0; i < kFlushEvery; ++i, ++r) {
        const Cell row[] = {u64(r), f64(amps(r))};
        w.append(t, row);
      }
      w.flush();
    }
    const std::uint64_t flushed = r;
    for (std::size_t i = 0; i < kUnflushed; ++i, ++r) {
      const Cell row[] = {u64(r), f64(amps(r))};
      w.append(t, row);
    }
    if (write(report_fd, &flushed, sizeof flushed) != sizeof flushed) _exit(5);
    raise(SIGKILL);  // while `w` is alive: nothing gets to close the file
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child failed: %s\n", e.what());
    _exit(3);
  }
  _exit(4);
}

/// Forks the writer, returns the rows it flushed before it was killed.
std::uint64_t killed_writer(const std::string& path, bool swmr) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  EXPECT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    write_and_die(path, swmr, fds[1]);
  }
  close(fds[1]);
  std::uint64_t flushed = 0;
  EXPECT_EQ(read(fds[0], &flushed, sizeof flushed), static_cast<ssize_t>(sizeof flushed));
  close(fds[0]);
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  return flushed;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The seq column as a plain read-only (non-SWMR) HDF5 open sees it: what every other tool sees.
std::vector<std::uint64_t> plain_open_seq(const std::string& path) {
  std::vector<std::uint64_t> seq;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return seq;
  const hid_t d = H5Dopen2(f, "drive0/measurements/seq", H5P_DEFAULT);
  if (d >= 0) {
    const hid_t space = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    seq.resize(n);
    if (n > 0 && H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, seq.data()) < 0) seq.clear();
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
  return seq;
}

void expect_rows(const H5Reader& r, std::uint64_t rows) {
  ASSERT_EQ(r.rows("drive0/measurements"), rows);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  const auto ia = r.read_f64("drive0/measurements", "ia");
  for (std::uint64_t i = 0; i < rows; ++i) {
    ASSERT_EQ(seq[i], i);
    ASSERT_EQ(ia[i], amps(i));
  }
}

TEST(H5Recovery, KilledSwmrWritersFileRecoveredOnACopyKeepsEveryFlushedRow) {
  test::ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::uint64_t flushed = killed_writer(path, true);
  ASSERT_EQ(flushed, kFlushes * kFlushEvery);
  const std::string original = bytes_of(path);
  ASSERT_TRUE(plain_open_seq(path).empty()) << "a killed writer's file should refuse a plain open (status flags set)";

  const std::string copy = recovered_path(path);
  EXPECT_EQ(copy, dir.file("run.recovered.h5"));
  recover_copy(path, copy);
  EXPECT_EQ(bytes_of(path), original) << "the original must stay as it was";
  EXPECT_GE(std::filesystem::file_size(copy), original.size()) << "nothing cut off";

  const auto seq = plain_open_seq(copy);
  ASSERT_EQ(seq.size(), flushed);
  for (std::uint64_t i = 0; i < flushed; ++i) ASSERT_EQ(seq[i], i);
  H5Reader r(copy);
  EXPECT_TRUE(r.recovery_note().empty()) << r.recovery_note();
  expect_rows(r, flushed);
  EXPECT_EQ(r.file_attribute("config"), "x: 1\n");
  // The copy is never overwritten.
  EXPECT_THROW(recover_copy(path, copy), RecordError);
}

TEST(H5Recovery, InPlaceRecoveryKeepsEveryFlushedRow) {
  test::ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::uint64_t flushed = killed_writer(path, true);
  clear_writer_flags(path);
  const auto seq = plain_open_seq(path);
  ASSERT_EQ(seq.size(), flushed);
  H5Reader r(path);
  expect_rows(r, flushed);
}

// A non-SWMR writer's file: the reader recovers a private copy by itself and says how to
// recover the file for other tools; the file itself is not touched.
TEST(H5Recovery, ReaderRecoversAKilledNonSwmrWritersFileOnAPrivateCopyAndSaysHow) {
  test::ScratchDir dir;
  const std::string path = dir.file("plain.h5");
  const std::uint64_t flushed = killed_writer(path, false);
  const std::string original = bytes_of(path);
  H5Reader r(path);
  EXPECT_NE(r.recovery_note().find("h5clear -s --increment"), std::string::npos) << r.recovery_note();
  EXPECT_NE(r.recovery_note().find("drivebench recover " + path), std::string::npos) << r.recovery_note();
  expect_rows(r, flushed);
  EXPECT_EQ(bytes_of(path), original);
}

TEST(H5Recovery, MissingFileIsAnErrorNamingIt) {
  test::ScratchDir dir;
  const std::string path = dir.file("none.h5");
  try {
    recover_copy(path, dir.file("copy.h5"));
    ADD_FAILURE() << "no exception";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("copy.h5")));
}

}  // namespace
}  // namespace drivebench::record
