// drivebench bench --compare: regressions between two benchmark
// results are visible as new/old ratios; a bad file is refused before any
// measurement starts.
#include <gtest/gtest.h>

#include <regex>

#include "drivebench/record/h5_writer.hpp"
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

// The parts added with the step costs (per-hop latency, NEDC sim speed, step costs,
// logger throughput, protocol candidates) are nested objects: every numeric
// leaf is compared by its dotted path, and a key only one side has is shown.
TEST(BenchCompare, NestedKeysOfTheNewPartsAreCompared) {
  const std::string dir = temp_dir("bench-compare-nested");
  write_file(dir + "/old.json", R"({"lockstep_hops": {"measurement_to_command": {"p50_us": 40, "p99_us": 200}},
    "nedc_sensorless_dtc": {"sim_seconds_per_wall_second": 4.0}, "step_cost_ns": {"controller_dtc": 100},
    "logger": {"max_samples_per_s": 1000000, "paced_10khz_drops": 0},
    "protocol": {"reliable_wait": {"steps_per_s": 20000}}, "load_average": {"start": 2.0}})");
  write_file(dir + "/new.json", R"({"lockstep_hops": {"measurement_to_command": {"p50_us": 30, "p99_us": 200}},
    "nedc_sensorless_dtc": {"sim_seconds_per_wall_second": 5.0}, "step_cost_ns": {"controller_dtc": 150},
    "logger": {"max_samples_per_s": 500000, "paced_10khz_drops": 0},
    "protocol": {"reliable_wait": {"steps_per_s": 25000}, "best_effort_resend_listener": {"steps_per_s": 30000}},
    "load_average": {"start": 4.0}})");
  const auto r = run_process({bin("drivebench"), "bench", "--compare", dir + "/old.json", "--with", dir + "/new.json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(lockstep_hops\.measurement_to_command\.p50_us\s+40\s+30\s+0\.75)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(nedc_sensorless_dtc\.sim_seconds_per_wall_second\s+4\s+5\s+1\.25)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(step_cost_ns\.controller_dtc\s+100\s+150\s+1\.50)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(logger\.max_samples_per_s\s+1e\+06\s+5e\+05\s+0\.50)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(protocol\.reliable_wait\.steps_per_s\s+2e\+04\s+2\.5e\+04\s+1\.25)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(protocol\.best_effort_resend_listener\.steps_per_s\s+-\s+3e\+04\s+new)"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(load_average\.start\s+2\s+4\s+2\.00)"))) << r.output;
}

// Per-hop latency of a lockstep run (`bench --hops-from`): a run file whose
// stamps are known (measurement k at k ms, estimate +10 us, load command
// +20 us, command +30 us, or +130 us every 10th step) gives exactly those hops.
TEST(BenchCompare, HopLatenciesFromTheRecordedStamps) {
  using namespace drivebench::record;
  const std::string file = temp_dir("bench-hops") + "/run.h5";
  {
    H5Writer w(file, {}, {.deflate_level = 0, .swmr = false, .overwrite = true});
    const std::vector<FieldSpec> fields{{"seq", FieldType::UInt64, "", ""}, {"publish_time_ns", FieldType::Int64, "ns", ""}};
    const int meas = w.add_table({"drive0/measurements", fields, {}});
    const int est = w.add_table({"drive0/estimate", fields, {}});
    const int cmd = w.add_table({"drive0/inverter_command", fields, {}});
    const int load = w.add_table({"drive0/load_command", fields, {}});
    w.start();
    for (std::uint64_t k = 0; k < 100; ++k) {
      const std::int64_t t = static_cast<std::int64_t>(k) * 1000000;
      auto row = [&](int table, std::int64_t at) { w.append(table, std::vector<Cell>{u64(k), i64(at)}); };
      row(meas, t);
      row(est, t + 10000);
      row(load, t + 20000);
      row(cmd, t + (k % 10 == 9 ? 130000 : 30000));
    }
    w.close();
  }
  const auto r = run_process({bin("drivebench"), "bench", "--hops-from", file});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto hop = [&](const std::string& name) {
    std::smatch m;
    const std::regex re("\\n\\s*" + name + R"(\s+.*?\s+([0-9]+)\s+([0-9.]+)\s+([0-9.]+)\s+([0-9]+)\n)");
    EXPECT_TRUE(std::regex_search(r.output, m, re)) << name << "\n" << r.output;
    return m.size() == 5 ? std::vector<double>{std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])} : std::vector<double>(4, -1.0);
  };
  EXPECT_EQ(hop("measurement_to_estimate"), (std::vector<double>{100, 10, 10, 10}));
  EXPECT_EQ(hop("measurement_to_load_command"), (std::vector<double>{100, 20, 20, 20}));
  // 90 steps at 30 us, 10 at 130 us: the median is 30, p99 and max 130.
  EXPECT_EQ(hop("measurement_to_command"), (std::vector<double>{100, 30, 130, 130}));
  // The command of step k is followed by measurement k+1, 1000 us after measurement k.
  EXPECT_EQ(hop("command_to_measurement"), (std::vector<double>{99, 970, 970, 970}));
  EXPECT_EQ(hop("step"), (std::vector<double>{99, 1000, 1000, 1000}));
  // Estimate k-1 (published 10 us after measurement k-1) feeds command k.
  EXPECT_EQ(hop("estimate_to_command"), (std::vector<double>{99, 1020, 1120, 1120}));
  // No reference table was recorded: the hop is there with no samples.
  EXPECT_EQ(hop("reference_to_command"), (std::vector<double>{0, 0, 0, 0}));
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
