// The raw Fast DDS graph of `drivebench bench --only graph` (issue 9): the
// reference over the same hops as the five-process lockstep loop. Every node
// must run every step in the loop's order, and the logger node must take all
// six topics' samples, or the reference would measure a different graph.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "process.hpp"

using namespace drivebench::testing;

TEST(BenchGraph, EveryNodeRunsEveryStepAndTheLoggerTakesEverySample) {
  const std::string dir = temp_dir("bench-graph");
  const auto r = run_process({bin("drivebench"), "bench", "--only", "graph", "--scenario", source("config/scenarios/vf-speed-steps.yaml"), "--graph-steps", "2000", "--domain", "148", "--json", dir + "/g.json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(; (\d+) steps\): (\d+) steps/s, (\d+) us of CPU per step \(all five\), logger node took (\d+) of (\d+) samples)")))
      << r.output;
  EXPECT_EQ(m[1], "2000");
  EXPECT_GT(std::stod(m[2]), 0.0);
  EXPECT_GT(std::stod(m[3]), 0.0);  // the five processes' CPU was read
  EXPECT_EQ(m[4], "12000");
  EXPECT_EQ(m[5], "12000");
  std::ifstream f(dir + "/g.json");
  std::stringstream json;
  json << f.rdbuf();
  EXPECT_TRUE(std::regex_search(json.str(), std::regex(R"("logger_samples": 12000)"))) << json.str();
}
