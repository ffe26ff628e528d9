// drivebench replay: a recorded lockstep run replayed into fresh
// processes gives the same results, bit for bit.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <regex>
#include <thread>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

extern char** environ;

using namespace drivebench;
using namespace drivebench::testing;

namespace {



constexpr std::uint64_t kSteps = 5000;  // 0.5 s at 10 kHz

/// One lockstep recording shared by the tests of this file (domain 50).
struct Original {
  std::string dir, scenario, file;
};
const Original& original() {
  static const Original o = [] {
    Original r;
    r.dir = temp_dir("replay-original");
    r.scenario = short_scenario(r.dir, "0.5");
    r.file = r.dir + "/run.h5";
    const auto run = run_process({bin("drivebench"), "run", "--scenario", r.scenario, "--out", r.file, "--domain", "50", "--report-only"});
    if (run.exit_code != 0) throw std::runtime_error("original run failed:\n" + run.output);
    return r;
  }();
  return o;
}

/// The same scenario from `drivebench sim` (same layout and values, no DDS): cheap input for the other tests.
const Original& simulated() {
  static const Original o = [] {
    Original r;
    r.dir = temp_dir("replay-sim");
    r.scenario = short_scenario(r.dir, "0.5");
    r.file = r.dir + "/sim.h5";
    const auto run = run_process({bin("drivebench"), "sim", "--scenario", r.scenario, "--out", r.file});
    // Exit 6: the scenario's criteria cannot be judged in 0.5 s (sim has no --report-only); the file is complete.
    if (run.exit_code != 0 && run.exit_code != 6) throw std::runtime_error("sim failed:\n" + run.output);
    return r;
  }();
  return o;
}

/// Every field of `table` except publish_time_ns equal bit for bit in both files.
void expect_table_equal(const record::H5Reader& a, const record::H5Reader& b, const std::string& table, std::uint64_t rows) {
  SCOPED_TRACE(table);
  ASSERT_EQ(a.rows(table), rows);
  ASSERT_EQ(b.rows(table), rows);
  const auto seq = b.read_u64(table, "seq");
  for (std::uint64_t k = 0; k < rows; ++k) ASSERT_EQ(seq[k], k) << "first wrong seq at row " << k;
  for (const auto& f : a.fields(table)) {
    if (f.name == "publish_time_ns") continue;  // stamped at each publication
    SCOPED_TRACE(f.name);
    if (f.type == record::FieldType::Float64) {
      const auto x = a.read_f64(table, f.name), y = b.read_f64(table, f.name);
      ASSERT_EQ(x.size(), y.size());
      for (std::size_t k = 0; k < x.size(); ++k) ASSERT_EQ(std::memcmp(&x[k], &y[k], sizeof(double)), 0) << "row " << k << ": " << x[k] << " vs " << y[k];
    } else if (f.type == record::FieldType::Int64) {
      ASSERT_EQ(a.read_i64(table, f.name), b.read_i64(table, f.name));
    } else {
      ASSERT_EQ(a.read_u64(table, f.name), b.read_u64(table, f.name));
    }
  }
}

/// The logger's completeness row for `topic`: received == expected == kSteps, no gaps, no drops.
bool report_complete(const std::string& report, const std::string& topic) {
  // received, expected, gaps, recorded, every, drops
  const std::string n = std::to_string(kSteps);
  const std::regex row("\\b" + topic + R"(\s+)" + n + R"(\s+)" + n + R"(\s+0\s+)" + n + R"(\s+1\s+0)");
  return std::regex_search(report, row);
}

}  // namespace

// The issue's acceptance: the measurements and references of a lockstep run,
// replayed as fast as the readers take them into a fresh estimator and
// logger, give the same estimate table, every field but the publish stamp.
TEST(Replay, MeasurementsIntoFreshEstimatorReproduceTheEstimateBitForBit) {
  const auto& orig = original();
  const std::string dir = temp_dir("replay-estimator");
  const std::vector<std::string> env{"DRIVEBENCH_PEERS=estimator,logger", "DRIVEBENCH_DOMAIN=51"};
  Background estimator({bin("drivebench-estimator"), "--config", orig.scenario}, dir + "/estimator.log", env);
  Background logger({bin("drivebench-logger"), "--config", orig.scenario, "--out", dir + "/replay.h5"}, dir + "/logger.log", env);
  const auto replay = run_process({bin("drivebench"), "replay", orig.file, "--rate", "max", "--topics", "measurements,reference", "--domain", "51"}, env);
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_NE(replay.output.find("last seq " + std::to_string(kSteps - 1)), std::string::npos) << replay.output;
  EXPECT_EQ(estimator.wait(60), 0) << read_file(dir + "/estimator.log");
  const int logger_rc = logger.wait(60);
  const std::string report = read_file(dir + "/logger.log");
  // The logger expects plant_truth because the "plant" is present, and the
  // replay does not publish it, so it refuses the recording as incomplete
  // (exit 1) until the logger treats the emulator-only plant_truth as
  // optional. Either way, only plant_truth may be
  // missing, and the topics that were replayed or computed are complete.
  if (logger_rc != 0) {
    EXPECT_EQ(logger_rc, 1) << report;
    EXPECT_TRUE(std::regex_search(report, std::regex(R"(plant_truth\s+0\s+)" + std::to_string(kSteps)))) << report;
  }
  for (const char* t : {"measurements", "estimate"}) EXPECT_TRUE(report_complete(report, t)) << t << "\n" << report;
  // reference: no scenario player is present, so the logger expects none, but it recorded the replayed ones.
  EXPECT_TRUE(std::regex_search(report, std::regex(R"(reference\s+)" + std::to_string(kSteps) + R"(\s+\d+\s+0\s+)" + std::to_string(kSteps) + R"(\s+1\s+0)"))) << report;

  record::H5Reader a(orig.file), b(dir + "/replay.h5");
  expect_table_equal(a, b, "drive0/estimate", kSteps);
  // The replayed topics themselves come back unchanged (from_cells inverts record_cells).
  expect_table_equal(a, b, "drive0/measurements", kSteps);
  expect_table_equal(a, b, "drive0/reference", kSteps);
}

// Every loop topic through replay -> DDS -> logger: the inverse mapping of
// every message type, and a logger that sees a complete lockstep run.
TEST(Replay, EveryRecordedTopicRoundTripsUnchanged) {
  const auto& orig = simulated();
  const std::string dir = temp_dir("replay-all");
  const std::vector<std::string> env{"DRIVEBENCH_PEERS=logger", "DRIVEBENCH_DOMAIN=52"};
  Background logger({bin("drivebench-logger"), "--config", orig.scenario, "--out", dir + "/replay.h5"}, dir + "/logger.log", env);
  const auto replay = run_process({bin("drivebench"), "replay", orig.file, "--rate", "max", "--domain", "52"}, env);
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_EQ(logger.wait(60), 0) << read_file(dir + "/logger.log");
  record::H5Reader a(orig.file), b(dir + "/replay.h5");
  for (const char* t : {"measurements", "plant_truth", "estimate", "inverter_command", "load_command", "reference"})
    expect_table_equal(a, b, std::string("drive0/") + t, kSteps);
}

TEST(Replay, RefusesUnknownTopicsAndMissingFiles) {
  const auto& orig = simulated();
  auto r = run_process({bin("drivebench"), "replay", orig.file, "--topics", "measurements,torque_demand", "--domain", "53"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("torque_demand"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "replay", "/nonexistent/run.h5", "--domain", "53"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/run.h5"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "replay", orig.file, "--rate", "fast", "--domain", "53"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fast"), std::string::npos) << r.output;
}
