#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/record/h5_reader.hpp"
#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

// Values that exercise every bit pattern class: irrational doubles, negatives, extremes.
double value_f(std::size_t r, std::size_t f) { return std::sin(0.001 * double(r) + double(f)) * 1e3 + 1e-9 * double(r); }
std::int64_t value_i(std::size_t r) { return static_cast<std::int64_t>(r * 7919) - 5'000'000'000LL; }
std::uint64_t value_u(std::size_t r) { return std::numeric_limits<std::uint64_t>::max() - r * 3; }
std::uint64_t value_b(std::size_t r) { return r % 256; }

TableSpec measurement_table() {
  return {"drive0/measurements",
          {{"seq", FieldType::UInt64, "", "control step k"},
           {"ia", FieldType::Float64, "A", "phase a current"},
           {"ib", FieldType::Float64, "A", "phase b current"},
           {"offset", FieldType::Int64, "count", "encoder count"},
           {"state", FieldType::UInt8, "", "switching state"}},
          {{"topic", "drive0/measurements"}, {"rate_hz", "10000"}}};
}

TEST(H5RoundTrip, SeveralTablesAllTypesManyChunksExactValues) {
  test::ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::string config = "motor:\n  rs: 11.05  # ohm\n  poles: 4\n";
  constexpr std::size_t kChunk = 64;
  constexpr std::size_t kRows = 3 * kChunk + 17;  // > 3 chunks and a partial one
  constexpr std::size_t kRows2 = 5;
  {
    H5Writer w(path, {{"drivebench_version", "0.1.0"}, {"config", config}, {"host", "bench1"}},
               {.chunk_rows = kChunk, .deflate_level = 4, .swmr = true});
    const int t0 = w.add_table(measurement_table());
    const int t1 = w.add_table({"drive0/estimate", {{"w", FieldType::Float64, "rad/s", "speed"}}, {}});
    w.start();
    for (std::size_t r = 0; r < kRows; ++r) {
      const Cell row[] = {u64(value_u(r)), f64(value_f(r, 1)), f64(value_f(r, 2)), i64(value_i(r)),
                          u64(value_b(r))};
      w.append(t0, row);
      if (r < kRows2) {
        const Cell row1[] = {f64(-double(r) / 3.0)};
        w.append(t1, row1);
      }
    }
    EXPECT_EQ(w.rows(t0), kRows);
    EXPECT_EQ(w.rows(t1), kRows2);
    w.close();
    w.close();  // idempotent
  }
  H5Reader r(path);
  EXPECT_TRUE(r.recovery_note().empty());
  EXPECT_EQ(r.tables(), (std::vector<std::string>{"drive0/estimate", "drive0/measurements"}));
  const auto fields = r.fields("drive0/measurements");
  ASSERT_EQ(fields.size(), 5u);
  const auto spec = measurement_table();
  for (std::size_t f = 0; f < fields.size(); ++f) {  // declared order, types, unit, description
    EXPECT_EQ(fields[f].name, spec.fields[f].name);
    EXPECT_EQ(fields[f].type, spec.fields[f].type);
    EXPECT_EQ(fields[f].unit, spec.fields[f].unit);
    EXPECT_EQ(fields[f].description, spec.fields[f].description);
  }
  ASSERT_EQ(r.rows("drive0/measurements"), kRows);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  const auto ia = r.read_f64("drive0/measurements", "ia");
  const auto ib = r.read_f64("drive0/measurements", "ib");
  const auto off = r.read_i64("drive0/measurements", "offset");
  const auto st = r.read_u64("drive0/measurements", "state");
  ASSERT_EQ(seq.size(), kRows);
  ASSERT_EQ(st.size(), kRows);
  for (std::size_t i = 0; i < kRows; ++i) {
    ASSERT_EQ(seq[i], value_u(i)) << i;
    ASSERT_EQ(ia[i], value_f(i, 1)) << i;  // bit-exact
    ASSERT_EQ(ib[i], value_f(i, 2)) << i;
    ASSERT_EQ(off[i], value_i(i)) << i;
    ASSERT_EQ(st[i], value_b(i)) << i;
  }
  const auto w = r.read_f64("drive0/estimate", "w");
  ASSERT_EQ(w.size(), kRows2);
  for (std::size_t i = 0; i < kRows2; ++i) EXPECT_EQ(w[i], -double(i) / 3.0);

  EXPECT_EQ(r.file_attribute("config"), config);
  EXPECT_EQ(r.file_attribute("host"), "bench1");
  EXPECT_EQ(r.file_attribute("drivebench_version"), "0.1.0");
  EXPECT_EQ(r.file_attribute("drivebench_layout"), "1");
  const auto ta = r.table_attributes("drive0/measurements");
  EXPECT_EQ(ta, spec.attributes);
  EXPECT_TRUE(r.table_attributes("drive0/estimate").empty());
}

TEST(H5RoundTrip, RangeReadsAndConversions) {
  test::ScratchDir dir;
  const std::string path = dir.file("range.h5");
  {
    H5Writer w(path, {}, {.chunk_rows = 8, .deflate_level = 0, .swmr = false});
    const int t = w.add_table({"t", {{"k", FieldType::Int64, "", ""}, {"b", FieldType::UInt8, "", ""}}, {}});
    w.start();
    for (int k = 0; k < 30; ++k) {
      const Cell row[] = {i64(k - 10), u64(k == 29 ? 300 : static_cast<std::uint64_t>(k))};
      w.append(t, row);
    }
  }  // destructor closes
  H5Reader r(path);
  EXPECT_EQ(r.read_i64("t", "k", 25, 100), (std::vector<std::int64_t>{15, 16, 17, 18, 19}));
  EXPECT_TRUE(r.read_i64("t", "k", 30, 5).empty());
  EXPECT_EQ(r.read_f64("t", "k", 0, 2), (std::vector<double>{-10.0, -9.0}));
  const auto b = r.read_i64("t", "b");  // UInt8 widens to int64
  ASSERT_EQ(b.size(), 30u);
  EXPECT_EQ(b[28], 28);
  EXPECT_EQ(b[29], 255);  // documented: values above 255 are clipped
}

TEST(H5RoundTrip, WriterRejectsMisuseWithClearMessages) {
  test::ScratchDir dir;
  const std::string path = dir.file("misuse.h5");
  H5Writer w(path, {}, {});
  EXPECT_THROW(w.add_table({"t", {}, {}}), RecordError);  // no fields
  EXPECT_THROW(w.add_table({"t", {{"a", FieldType::Float64, "", ""}, {"a", FieldType::Int64, "", ""}}, {}}),
               RecordError);
  EXPECT_THROW(w.add_table({"", {{"a", FieldType::Float64, "", ""}}, {}}), RecordError);
  const int t = w.add_table({"t", {{"a", FieldType::Float64, "", ""}}, {}});
  EXPECT_THROW(w.add_table({"/t/", {{"b", FieldType::Float64, "", ""}}, {}}), RecordError);
  const Cell row[] = {f64(1.0), f64(2.0)};
  EXPECT_THROW(w.append(t, std::span<const Cell>(row, 1)), RecordError);  // before start
  w.start();
  try {
    w.append(t, row);
    FAIL() << "wrong row width accepted";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("1 fields, row has 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.append(7, std::span<const Cell>(row, 1)), RecordError);
  EXPECT_THROW(w.add_table({"u", {{"a", FieldType::Float64, "", ""}}, {}}), RecordError);
  w.close();
  // An existing recording is not overwritten unless asked.
  try {
    H5Writer again(path, {}, {});
    FAIL() << "existing file overwritten";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(H5Writer(path, {}, {.overwrite = true}));
}

TEST(H5RoundTrip, ConstructorErrorNamesThePath) {
  const std::string path = "/nonexistent-dir-drivebench/x/run.h5";
  try {
    H5Writer w(path, {}, {});
    FAIL() << "created a file in a missing directory";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// The config attribute holds the whole YAML text: far above HDF5's 64 KiB compact-attribute
// limit, and UTF-8 (units like Ω, °C).
TEST(H5RoundTrip, LargeUtf8ConfigAndUnits) {
  test::ScratchDir dir;
  const std::string path = dir.file("big.h5");
  std::string config;
  for (int i = 0; config.size() < 300000; ++i) config += "param_" + std::to_string(i) + ": 1.5  # Ω, °C\n";
  {
    H5Writer w(path, {{"config", config}}, {});
    w.add_table({"plant/truth", {{"temp", FieldType::Float64, "°C", "winding temperature θ"}}, {{"note", "µs"}}});
    w.start();
  }
  H5Reader r(path);
  EXPECT_EQ(r.file_attribute("config"), config);
  EXPECT_EQ(r.fields("plant/truth").at(0).unit, "°C");
  EXPECT_EQ(r.fields("plant/truth").at(0).description, "winding temperature θ");
  EXPECT_EQ(r.table_attributes("plant/truth").at("note"), "µs");
  EXPECT_EQ(r.rows("plant/truth"), 0u);
  EXPECT_TRUE(r.read_f64("plant/truth", "temp").empty());
}

}  // namespace
}  // namespace drivebench::record
