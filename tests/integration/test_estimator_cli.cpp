// Estimator tools of the CLI: `fll-bench --plot` writes a PNG like
// thesis Fig 4.10 and refuses bad paths clearly; `estimator-map` prints the
// accuracy table and JSON and refuses bad options. No DDS.
#include <gtest/gtest.h>

#include <filesystem>

#include "process.hpp"

using namespace drivebench::testing;

TEST(FllBenchPlot, WritesAPngOfTheThreeCases) {
  const std::string dir = temp_dir("fll-plot");
  const std::string png = dir + "/fig410.png";
  const auto r = run_process({bin("drivebench"), "fll-bench", "--plot", png});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ripple max|f-f1|"), std::string::npos) << r.output;  // the table is still printed
  EXPECT_NE(r.output.find("plot: " + png), std::string::npos) << r.output;
  const std::string bytes = read_file(png);
  ASSERT_GT(bytes.size(), 20000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  // A custom run of one estimator plots too.
  const std::string one = dir + "/one.png";
  const auto c = run_process({bin("drivebench"), "fll-bench", "--estimator", "sogi", "--dc", "0.1", "--plot", one});
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(read_file(one).substr(1, 3), "PNG");
}

TEST(FllBenchPlot, BadPathsAreAClearError) {
  const std::string dir = temp_dir("fll-plot-bad");
  auto r = run_process({bin("drivebench"), "fll-bench", "--plot", dir + "/no/such/dir/f.png"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "fll-bench", "--plot", dir + "/f.jpg"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("name it *.png"), std::string::npos) << r.output;
  std::filesystem::create_directories(dir + "/taken.png");
  r = run_process({bin("drivebench"), "fll-bench", "--plot", dir + "/taken.png"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
}

TEST(EstimatorMapCli, PrintsTheTableAndJson) {
  auto r = run_process({bin("drivebench"), "estimator-map", "--speeds", "800", "--loads", "0,1"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mesogi"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("worst |speed error|"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "estimator-map", "--speeds", "1000", "--loads", "1", "--estimators", "mesogi",
                   "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.front(), '[');
  EXPECT_NE(r.output.find("\"estimator\": \"mesogi\""), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\"sogi\""), std::string::npos) << r.output;
}

TEST(EstimatorMapCli, BadOptionsAreAClearError) {
  auto r = run_process({bin("drivebench"), "estimator-map", "--estimators", "ekf"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown estimator 'ekf'"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "estimator-map", "--speeds", "400:fast:200"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--speeds"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "estimator-map", "--speeds", "400", "--loads", "40"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot be held"), std::string::npos) << r.output;
}
