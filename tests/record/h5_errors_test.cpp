#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>

#include "drivebench/record/h5_reader.hpp"
#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

/// Runs `f`, expects a RecordError whose message contains every one of `parts`.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const RecordError& e) {
    const std::string what = e.what();
    for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

TEST(H5Errors, MissingFile) {
  test::ScratchDir dir;
  const std::string path = dir.file("nope.h5");
  expect_error([&] { H5Reader r(path); }, {path, "no such file"});
}

TEST(H5Errors, NotAnHdf5File) {
  test::ScratchDir dir;
  const std::string path = dir.file("text.h5");
  std::ofstream(path) << "seq,ia\n1,2\n";
  expect_error([&] { H5Reader r(path); }, {path, "not an HDF5 file"});
}

TEST(H5Errors, Hdf5FileWithoutDrivebenchMarker) {
  test::ScratchDir dir;
  const std::string path = dir.file("foreign.h5");
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gcreate2(f, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  H5Gclose(g);
  H5Fclose(f);
  expect_error([&] { H5Reader r(path); }, {path, "not a drivebench file", "drivebench_layout"});
}

class H5ErrorsOnRun : public ::testing::Test {
 protected:
  void SetUp() override {
    H5Writer w(dir_.file("run.h5"), {{"host", "h"}}, {.chunk_rows = 16});
    const int t = w.add_table({"drive0/measurements", {{"ia", FieldType::Float64, "A", ""}, {"k", FieldType::Int64, "", ""}}, {}});
    w.start();
    const Cell row[] = {f64(1.5), i64(-2)};
    w.append(t, row);
  }
  test::ScratchDir dir_;
};

TEST_F(H5ErrorsOnRun, UnknownTableIsNamedAndKnownTablesListed) {
  H5Reader r(dir_.file("run.h5"));
  expect_error([&] { r.fields("drive0/measurement"); }, {"unknown table 'drive0/measurement'", "drive0/measurements"});
  expect_error([&] { r.read_f64("drive1/measurements", "ia"); }, {"unknown table 'drive1/measurements'"});
  expect_error([&] { r.rows("drive0"); }, {"unknown table 'drive0'"});  // a group without datasets
  expect_error([&] { r.table_attributes("x"); }, {"unknown table 'x'"});
}

TEST_F(H5ErrorsOnRun, UnknownFieldIsNamedAndKnownFieldsListed) {
  H5Reader r(dir_.file("run.h5"));
  expect_error([&] { r.read_f64("drive0/measurements", "ib"); },
               {"unknown field 'ib'", "drive0/measurements", "ia, k"});
  EXPECT_EQ(r.read_f64("drive0/measurements", "ia"), std::vector<double>{1.5});
}

TEST_F(H5ErrorsOnRun, WrongTypeAndMissingAttributeAreNamed) {
  H5Reader r(dir_.file("run.h5"));
  expect_error([&] { r.read_i64("drive0/measurements", "ia"); }, {"drive0/measurements/ia", "float64", "int64"});
  expect_error([&] { r.read_u64("drive0/measurements", "k"); }, {"drive0/measurements/k", "int64", "uint64"});
  EXPECT_EQ(r.read_f64("drive0/measurements", "k"), std::vector<double>{-2.0});
  expect_error([&] { r.file_attribute("config"); }, {"no file attribute 'config'", "host"});
}

}  // namespace
}  // namespace drivebench::record
