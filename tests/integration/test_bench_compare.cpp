// drivebench bench --compare (issue 9): regressions between two benchmark
// results are visible as new/old ratios; a bad file is refused before any
// measurement starts.
#include <gtest/gtest.h>

#include <regex>

#include "process.hpp"

using namespace drivebench::testing;

TEST(BenchCompare, RatiosOfTwoResultsPerNumber) {
  const std::string dir = temp_dir("bench-compare");
  write_file(dir + "/old.json", R"({"lockstep_steps_per_s": 2000, "ping_pong": {"rtt_p50_us": 40.0}, "realtime_10khz": {"late_percent": 10}})");
  write_file(dir + "/new.json", R"({"lockstep_steps_per_s": 3000, "ping_pong": {"rtt_p50_us": 50.0}, "realtime_10khz": {"late_percent": 10}, "sim_steps_per_s_recording": 5})");
  const auto r = run_process({bin("drivebench"), "bench", "--compare", dir + "/old.json", "--with", dir + "/new.json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(lockstep_steps_per_s\s+2000\s+3000\s+1\.50)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(ping_pong\.rtt_p50_us\s+40\s+50\s+1\.25)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(realtime_10khz\.late_percent\s+10\s+10\s+1\.00)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(sim_steps_per_s_recording\s+-\s+5\s+new)"))) << r.output;
  // The result committed under bench/ is readable by the same code.
  const auto c = run_process({bin("drivebench"), "bench", "--compare", source("bench/2026-12-12-vm-quick.json"), "--with", dir + "/new.json"});
  EXPECT_EQ(c.exit_code, 0) << c.output;
}

TEST(BenchCompare, BadFilesAreRefusedBeforeMeasuring) {
  const std::string dir = temp_dir("bench-compare-bad");
  write_file(dir + "/bad.json", "{not json");
  auto r = run_process({bin("drivebench"), "bench", "--compare", dir + "/bad.json"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.json' is not JSON"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ping-pong"), std::string::npos) << r.output;  // nothing was measured
  r = run_process({bin("drivebench"), "bench", "--with", dir + "/bad.json"});
  EXPECT_NE(r.exit_code, 0);
}
