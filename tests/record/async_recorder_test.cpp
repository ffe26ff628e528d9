#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "drivebench/record/async_recorder.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

H5Writer two_table_writer(const std::string& path) {
  H5Writer w(path, {}, {.chunk_rows = 256});
  w.add_table({"a", {{"producer", FieldType::UInt8, "", ""}, {"i", FieldType::UInt64, "", ""}, {"x", FieldType::Float64, "", ""}}, {}});
  w.add_table({"b", {{"i", FieldType::Int64, "", ""}}, {}});
  return w;
}

TEST(AsyncRecorder, TwoProducersBigQueueEveryRowWrittenNoDrops) {
  test::ScratchDir dir;
  const std::string path = dir.file("async.h5");
  constexpr std::uint64_t kRows = 20000;  // per producer
  AsyncRecorder rec(two_table_writer(path), 2 * kRows + 10, std::chrono::milliseconds(5));
  auto produce = [&](std::uint64_t p) {
    for (std::uint64_t i = 0; i < kRows; ++i) {
      const Cell row[] = {u64(p), u64(i), f64(double(i) * 0.25 + double(p))};
      EXPECT_TRUE(rec.push(0, row));
    }
  };
  std::thread t1(produce, 1), t2(produce, 2);
  const Cell b[] = {i64(-7)};
  EXPECT_TRUE(rec.push(1, b));
  t1.join();
  t2.join();
  rec.stop();
  const auto s = rec.stats();
  EXPECT_EQ(s.written, (std::vector<std::uint64_t>{2 * kRows, 1}));
  EXPECT_EQ(s.dropped, (std::vector<std::uint64_t>{0, 0}));
  EXPECT_TRUE(s.error.empty());

  H5Reader r(path);
  ASSERT_EQ(r.rows("a"), 2 * kRows);
  const auto producer = r.read_u64("a", "producer");
  const auto idx = r.read_u64("a", "i");
  const auto x = r.read_f64("a", "x");
  // Each producer's rows arrive complete and in its own order, interleaved with the other's.
  std::uint64_t next[3] = {0, 0, 0};
  for (std::size_t k = 0; k < producer.size(); ++k) {
    const auto p = producer[k];
    ASSERT_TRUE(p == 1 || p == 2);
    ASSERT_EQ(idx[k], next[p]++);
    ASSERT_EQ(x[k], double(idx[k]) * 0.25 + double(p));
  }
  EXPECT_EQ(next[1], kRows);
  EXPECT_EQ(next[2], kRows);
  EXPECT_EQ(r.read_i64("b", "i"), std::vector<std::int64_t>{-7});
}

TEST(AsyncRecorder, TinyQueueCountsDropsAndWrittenPlusDroppedEqualsPushed) {
  test::ScratchDir dir;
  const std::string path = dir.file("tiny.h5");
  constexpr std::uint64_t kRows = 30000;
  AsyncRecorder rec(two_table_writer(path), 2, std::chrono::milliseconds(1));
  std::atomic<std::uint64_t> accepted{0};
  auto produce = [&](std::uint64_t p) {
    for (std::uint64_t i = 0; i < kRows; ++i) {
      const Cell row[] = {u64(p), u64(i), f64(0.0)};
      if (rec.push(0, row)) accepted.fetch_add(1);
    }
  };
  std::thread t1(produce, 1), t2(produce, 2);
  t1.join();
  t2.join();
  rec.stop();
  const auto s = rec.stats();
  EXPECT_EQ(s.written[0] + s.dropped[0], 2 * kRows);
  EXPECT_EQ(s.written[0], accepted.load());
  EXPECT_GT(s.dropped[0], 0u);  // 60000 pushes through a 2-row queue cannot all fit
  H5Reader r(path);
  EXPECT_EQ(r.rows("a"), s.written[0]);
  // Whatever was kept is still in per-producer order.
  const auto producer = r.read_u64("a", "producer");
  const auto idx = r.read_u64("a", "i");
  std::int64_t last[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < producer.size(); ++k) {
    ASSERT_GT(static_cast<std::int64_t>(idx[k]), last[producer[k]]);
    last[producer[k]] = static_cast<std::int64_t>(idx[k]);
  }
}

TEST(AsyncRecorder, BadRowsAreRejectedAndPushAfterStopIsADrop) {
  test::ScratchDir dir;
  AsyncRecorder rec(two_table_writer(dir.file("bad.h5")), 16);
  const Cell one[] = {i64(1)};
  EXPECT_FALSE(rec.push(0, one));  // table 0 has 3 fields
  EXPECT_FALSE(rec.push(5, one));  // no table 5
  EXPECT_FALSE(rec.push(-1, one));
  EXPECT_TRUE(rec.push(1, one));
  rec.stop();
  rec.stop();  // idempotent
  EXPECT_FALSE(rec.push(1, one));
  const auto s = rec.stats();
  EXPECT_EQ(s.rejected, 3u);
  EXPECT_EQ(s.written, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(s.dropped, (std::vector<std::uint64_t>{0, 1}));
}

TEST(AsyncRecorder, PushWaitOnATinyQueueLosesNothing) {
  // The in-process sim's producer: it may wait for the writer thread, never drop.
  test::ScratchDir dir;
  const std::string path = dir.file("wait.h5");
  constexpr std::uint64_t kRows = 5000;
  AsyncRecorder rec(two_table_writer(path), 4);
  for (std::uint64_t i = 0; i < kRows; ++i) {
    const Cell row[] = {u64(3), u64(i), f64(double(i) * 0.5)};
    ASSERT_TRUE(rec.push_wait(0, row));
  }
  const Cell one[] = {i64(1)};
  EXPECT_FALSE(rec.push_wait(0, one));  // a bad row is refused at once, not waited on
  rec.stop();
  EXPECT_FALSE(rec.push_wait(1, one));  // stopped: refused, counted as a drop
  const auto s = rec.stats();
  EXPECT_EQ(s.written, (std::vector<std::uint64_t>{kRows, 0}));
  EXPECT_EQ(s.dropped, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(s.rejected, 1u);
  H5Reader r(path);
  ASSERT_EQ(r.rows("a"), kRows);
  const auto idx = r.read_u64("a", "i");
  for (std::uint64_t k = 0; k < kRows; ++k) ASSERT_EQ(idx[k], k);
}

}  // namespace
}  // namespace drivebench::record
