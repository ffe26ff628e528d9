// drivebench plot: standard figures of a recorded run, and clear
// errors for what it cannot plot.
#include <gtest/gtest.h>

#include <filesystem>

#include "process.hpp"

using namespace drivebench::testing;

TEST(Plot, FiguresOfARecordedRunAreWrittenAsPng) {
  const std::string dir = temp_dir("plot");
  const std::string scenario = short_scenario(dir, "0.5");
  const std::string run = dir + "/run.h5";
  ASSERT_EQ(run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", run}).exit_code, 6);  // too short to judge; recorded anyway
  for (const std::string figure : {"overview", "flux", "estimator"}) {
    const std::string png = dir + "/" + figure + ".png";
    const auto r = run_process({bin("drivebench"), "plot", run, "--figure", figure, "--out", png});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(png), std::string::npos) << r.output;
    const std::string bytes = read_file(png);
    ASSERT_GT(bytes.size(), 10000u) << figure;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << figure;
  }
  // Default output name: next to the run file.
  ASSERT_EQ(run_process({bin("drivebench"), "plot", run}).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/run-overview.png"));
}

TEST(Plot, BadInputIsAClearError) {
  const std::string dir = temp_dir("plot-bad");
  auto r = run_process({bin("drivebench"), "plot", dir + "/missing.h5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing.h5: no such file"), std::string::npos) << r.output;
  write_file(dir + "/text.h5", "not hdf5\n");
  r = run_process({bin("drivebench"), "plot", dir + "/text.h5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a readable HDF5 file"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "plot", dir + "/text.h5", "--figure", "bode"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown figure 'bode'"), std::string::npos) << r.output;
}
