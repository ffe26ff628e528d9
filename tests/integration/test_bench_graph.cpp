// The raw Fast DDS graph of `drivebench bench --only graph`: the
// reference over the same hops as the five-process lockstep loop. Every node
// must run every step in the loop's order, and the logger node must take all
// six topics' samples, or the reference would measure a different graph.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "process.hpp"

using namespace drivebench::testing;

TEST(BenchGraph, EveryNodeRunsEveryStepAndTheLoggerTakesEverySample) {
  const std::string dir = temp_dir("bench-graph");
  const auto r = run_process({bin("drivebench"), "bench", "--only", "graph", "--scenario", source("config/scenarios/vf-speed-steps.yaml"), "--graph-steps", "2000", "--domain", "148", "--json", dir + "/g.json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Both graphs: five processes, and four nodes in one process with the logger apart.
  const std::regex line(R"(\((5 processes|composed)[^;]*; (\d+) steps\): (\d+) steps/s, (\d+) us of CPU per step \(all processes\), logger node took (\d+) of (\d+) samples)");
  std::vector<std::string> seen;
  for (auto it = std::sregex_iterator(r.output.begin(), r.output.end(), line); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    seen.push_back(m[1]);
    EXPECT_EQ(m[2], "2000") << m[0];
    EXPECT_GT(std::stod(m[3]), 0.0) << m[0];
    EXPECT_GT(std::stod(m[4]), 0.0) << m[0];  // the processes' CPU was read
    EXPECT_EQ(m[5], "12000") << m[0];
    EXPECT_EQ(m[6], "12000") << m[0];
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"5 processes", "composed"})) << r.output;
  std::ifstream f(dir + "/g.json");
  std::stringstream json;
  json << f.rdbuf();
  EXPECT_TRUE(std::regex_search(json.str(), std::regex(R"("logger_samples": 12000)"))) << json.str();
}
