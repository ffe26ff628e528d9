// Throughput of the recorder for a 40-field table (the widest topic is ~30 fields).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "drivebench/record/async_recorder.hpp"
#include "drivebench/record/h5_writer.hpp"

namespace {

using namespace drivebench::record;

TableSpec wide_table() {
  TableSpec t{"drive0/wide", {}, {}};
  t.fields.push_back({"seq", FieldType::UInt64, "", ""});
  for (int f = 1; f < 40; ++f) t.fields.push_back({"x" + std::to_string(f), FieldType::Float64, "", ""});
  return t;
}

std::string bench_path() {
  return (std::filesystem::temp_directory_path() / ("drivebench_bench_" + std::to_string(getpid()) + ".h5")).string();
}

// Rows/s through H5Writer::append, including the chunk writes and deflate (close at the end).
void BM_H5WriterAppend40Fields(benchmark::State& state) {
  const std::string path = bench_path();
  std::vector<Cell> row(40);
  std::uint64_t rows = 0;
  for (auto _ : state) {
    state.PauseTiming();
    H5Writer w(path, {}, {.deflate_level = static_cast<int>(state.range(0)), .overwrite = true});
    const int t = w.add_table(wide_table());
    w.start();
    state.ResumeTiming();
    for (int i = 0; i < 100000; ++i) {
      row[0].u64 = rows;
      for (int f = 1; f < 40; ++f) row[f].f64 = 1e-3 * double(i) * f;  // smooth signals
      w.append(t, row);
      ++rows;
    }
    w.close();
  }
  state.SetItemsProcessed(static_cast<int64_t>(rows));
  std::filesystem::remove(path);
}
BENCHMARK(BM_H5WriterAppend40Fields)->Arg(0)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

// Producer-side cost of AsyncRecorder::push for rows that are accepted: each iteration pushes a
// batch that fits the queue, then (timer paused) waits for the writer thread to drain it.
void BM_AsyncRecorderPush40Fields(benchmark::State& state) {
  const std::string path = bench_path();
  H5Writer w(path, {}, {.deflate_level = 1, .overwrite = true});
  const int t = w.add_table(wide_table());
  constexpr int kBatch = 4096;
  AsyncRecorder rec(std::move(w), kBatch);
  std::vector<Cell> row(40);
  for (auto& c : row) c.f64 = 1.0;
  std::uint64_t pushed = 0, ok = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) ok += rec.push(t, row) ? 1 : 0;
    pushed += kBatch;
    state.PauseTiming();
    while (rec.stats().written[0] < ok) std::this_thread::yield();
    state.ResumeTiming();
  }
  rec.stop();
  state.SetItemsProcessed(static_cast<int64_t>(pushed));
  state.counters["dropped"] = static_cast<double>(pushed - ok);
  std::filesystem::remove(path);
}
BENCHMARK(BM_AsyncRecorderPush40Fields);

}  // namespace
