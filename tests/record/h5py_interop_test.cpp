// Files must be readable by other tools: tools/h5_reader_example.py (Debian's h5py) reads a run
// written by H5Writer and prints what we wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

#include "drivebench/record/h5_writer.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  status = pclose(pipe);
  return out;
}

TEST(H5pyInterop, ExampleScriptReadsOurFile) {
  int status = -1;
  run("/usr/bin/python3 -c 'import h5py' 2>/dev/null", status);
  if (status != 0) GTEST_SKIP() << "Debian's /usr/bin/python3 with h5py (python3-h5py) not installed";
  test::ScratchDir dir;
  const std::string path = dir.file("run.h5");
  {
    H5Writer w(path, {{"drivebench_version", "0.1.0-test"}, {"host", "benchhost"}}, {.chunk_rows = 4});
    const int t = w.add_table({"drive0/estimate", {{"seq", FieldType::UInt64, "", ""}, {"w", FieldType::Float64, "rad/s", "rotor speed"}}, {}});
    w.start();
    for (std::uint64_t i = 0; i < 6; ++i) {
      const Cell row[] = {u64(i + 100), f64(0.5 * double(i))};
      w.append(t, row);
    }
  }
  const std::string script = std::string(DRIVEBENCH_SOURCE_DIR) + "/tools/h5_reader_example.py";
  const std::string listing = run(script + " " + path + " 2>&1", status);
  EXPECT_EQ(status, 0) << listing;
  EXPECT_NE(listing.find("drivebench_version: 0.1.0-test"), std::string::npos) << listing;
  EXPECT_NE(listing.find("drive0/estimate: 6 rows"), std::string::npos) << listing;
  EXPECT_NE(listing.find("[rad/s] rotor speed"), std::string::npos) << listing;
  const std::string rows = run(script + " " + path + " drive0/estimate 2>&1", status);
  EXPECT_EQ(status, 0) << rows;
  EXPECT_NE(rows.find("seq,w\n100,0.0\n101,0.5\n"), std::string::npos) << rows;
  EXPECT_NE(rows.find("105,2.5\n"), std::string::npos) << rows;
}

}  // namespace
}  // namespace drivebench::record
