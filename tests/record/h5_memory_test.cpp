// A SWMR writer must not keep what it has written in memory: the logger runs for hours.
// HDF5 keeps a per-dataset chunk cache (1 MB by default) that a SWMR writer filled with every
// finished chunk; with ~150 fields that is ~150 MB of growth over the first hour of a run.
// Measured as heap bytes in use (mallinfo2), which does not depend on what earlier tests freed.
#include <gtest/gtest.h>
#include <malloc.h>

#include <string>
#include <vector>

#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

TEST(H5Memory, SwmrWriterHeapStaysFlatWhileAppending) {
  test::ScratchDir dir;
  constexpr int kTables = 2, kFields = 30;
  constexpr std::size_t kRows = 24000, kFlushEvery = 1000;
  H5Writer::Options opts;
  opts.swmr = true;
  opts.chunk_rows = 1024;
  H5Writer w(dir.file("grow.h5"), {}, opts);
  for (int t = 0; t < kTables; ++t) {
    TableSpec spec{"drive0/t" + std::to_string(t), {}, {}};
    for (int f = 0; f < kFields; ++f)
      spec.fields.push_back({"f" + std::to_string(f), FieldType::Float64, "", ""});
    w.add_table(spec);
  }
  w.start();
  std::vector<Cell> row(kFields);
  std::size_t after_warmup = 0;
  for (std::size_t r = 0; r < kRows; ++r) {
    for (int f = 0; f < kFields; ++f) row[static_cast<std::size_t>(f)] = f64(0.001 * double(r) + f);
    for (int t = 0; t < kTables; ++t) w.append(t, row);
    if ((r + 1) % kFlushEvery == 0) w.flush();
    if (r + 1 == 2 * opts.chunk_rows) after_warmup = heap_in_use();
  }
  w.flush();
  const std::size_t at_end = heap_in_use();
  const double written_mb = double((kRows - 2 * opts.chunk_rows) * kTables * kFields * 8) / 1e6;
  const double grown_mb = (double(at_end) - double(after_warmup)) / 1e6;
  // Before the fix the heap grew by about the data written (~10 MB here); allow a tenth.
  EXPECT_LT(grown_mb, 0.1 * written_mb) << "heap grew " << grown_mb << " MB while writing "
                                        << written_mb << " MB";
  w.close();
}

}  // namespace
}  // namespace drivebench::record
