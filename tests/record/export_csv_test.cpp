#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "drivebench/record/export_csv.hpp"
#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

class ExportCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    H5Writer w(path(), {}, {.chunk_rows = 4});
    const int m = w.add_table({"drive0/measurements", {{"seq", FieldType::UInt64, "", ""}, {"ia", FieldType::Float64, "A", ""}, {"k", FieldType::Int64, "", ""}, {"s", FieldType::UInt8, "", ""}}, {}});
    const int e = w.add_table({"drive0/estimate", {{"w", FieldType::Float64, "rad/s", ""}}, {}});
    w.add_table({"drive1/estimate", {{"w", FieldType::Float64, "rad/s", ""}}, {}});
    w.start();
    for (std::uint64_t i = 0; i < 10; ++i) {
      const Cell row[] = {u64(i), f64(0.1 * double(i)), i64(-static_cast<std::int64_t>(i)), u64(i * 20)};
      w.append(m, row);
    }
    const Cell row[] = {f64(1.0 / 3.0)};
    w.append(e, row);
  }
  std::string path() const { return dir_.file("run.h5"); }
  test::ScratchDir dir_;
};

TEST_F(ExportCsv, OneFilePerTableHeaderAndExactValues) {
  H5Reader r(path());
  const auto out_dir = dir_.path() / "csv";
  const auto files = export_csv(r, out_dir);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[1].table, "drive0/measurements");
  EXPECT_EQ(files[1].path, out_dir / "drive0.measurements.csv");
  EXPECT_EQ(files[1].rows, 10u);
  const auto lines = lines_of(files[1].path);
  ASSERT_EQ(lines.size(), 11u);
  EXPECT_EQ(lines[0], "seq,ia,k,s");
  for (std::uint64_t i = 0; i < 10; ++i) {
    std::istringstream row(lines[i + 1]);
    std::string seq, ia, k, s;
    std::getline(row, seq, ',');
    std::getline(row, ia, ',');
    std::getline(row, k, ',');
    std::getline(row, s, ',');
    EXPECT_EQ(std::stoull(seq), i);
    EXPECT_EQ(std::stod(ia), 0.1 * double(i));  // shortest round-trip text gives the same double
    EXPECT_EQ(std::stoll(k), -static_cast<long long>(i));
    EXPECT_EQ(std::stoull(s), i * 20);
  }
  const auto est = lines_of(files[0].path);
  ASSERT_EQ(est.size(), 2u);
  EXPECT_EQ(std::stod(est[1]), 1.0 / 3.0);
  EXPECT_EQ(lines_of(files[2].path), std::vector<std::string>{"w"});  // header only
}

TEST_F(ExportCsv, SelectsTablesByPathOrUniqueLastComponent) {
  H5Reader r(path());
  EXPECT_EQ(select_tables(r, {"measurements", "drive1/estimate"}),
            (std::vector<std::string>{"drive0/measurements", "drive1/estimate"}));
  const auto out_dir = dir_.path() / "some";
  const auto files = export_csv(r, out_dir, {"measurements"});
  ASSERT_EQ(files.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(out_dir / "drive0.measurements.csv"));
  EXPECT_FALSE(std::filesystem::exists(out_dir / "drive0.estimate.csv"));
}

TEST_F(ExportCsv, UnknownOrAmbiguousTopicIsAnError) {
  H5Reader r(path());
  try {
    select_tables(r, {"loadgen"});
    FAIL();
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("no table 'loadgen'"), std::string::npos) << e.what();
  }
  try {
    select_tables(r, {"estimate"});
    FAIL();
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace drivebench::record
