// Dynamometer (imposed-speed) mode through the scenario: the load
// generator demands the shaft speed (load.speed_rpm) and the plant holds it,
// in `drivebench sim` and in the five-process lockstep loop alike.
#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

constexpr double kRpm = 2.0 * M_PI / 60.0;

// 0.6 s: a ramp to 1000 rpm in 0.3 s, then a hold; the V/f reference is the same profile.
std::string dyno_scenario(const std::string& dir) {
  const std::string profile = "{type: ramps, points: [[0, 0], [0.3, 1000], [0.6, 1000]]}";
  return scenario_variant(dir, "dyno",
                          {{"duration: 6.0", "duration: 0.6"},
                           {"protection: {max_current: 12, max_speed_rpm: 3000}",
                            "protection: {max_current: 12, max_speed_rpm: 3000}\n  mechanics: {imposed_speed: true}"},
                           {"speed_rpm: {type: steps, points: [[0, 1200], [2, 1400], [4, 1000]]}", "speed_rpm: " + profile},
                           {"torque: {type: constant, value: 1.0}", "speed_rpm: " + profile}});
}

double profile_rpm(double t) { return t < 0.3 ? 1000.0 * t / 0.3 : 1000.0; }

// The recorded truth speed is the demanded one: the load command of step k-1
// applies over step k, and the truth published at step k is the state after
// step k-1, so truth[k] == load_command.speed[k-2] exactly.
void expect_follows_profile(const std::string& file) {
  record::H5Reader r(file);
  const auto w = r.read_f64("drive0/plant_truth", "omega_m");
  const auto t = r.read_f64("drive0/load_command", "sim_time");
  const auto demand = r.read_f64("drive0/load_command", "speed");
  const auto torque = r.read_f64("drive0/load_command", "torque");
  const auto te = r.read_f64("drive0/plant_truth", "te");
  ASSERT_EQ(w.size(), 6000u);
  ASSERT_EQ(demand.size(), w.size());
  for (std::size_t k = 0; k < demand.size(); ++k) {
    ASSERT_NEAR(demand[k], profile_rpm(t[k]) * kRpm, 1e-9) << "load.speed_rpm as played, step " << k;
    ASSERT_EQ(torque[k], 0.0) << "no torque demand in dynamometer mode";
  }
  for (std::size_t k = 2; k < w.size(); ++k) ASSERT_EQ(w[k], demand[k - 2]) << "step " << k;
  // The motor is really driven meanwhile (the dyno absorbs its torque).
  double te_max = 0.0;
  for (double x : te) te_max = std::max(te_max, std::abs(x));
  EXPECT_GT(te_max, 0.1);
}

}  // namespace

TEST(Dynamometer, SimTracksTheImposedSpeedProfile) {
  const std::string dir = temp_dir("dyno-sim");
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", dyno_scenario(dir), "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;  // 0.6 s is shorter than the criteria's settle time
  expect_follows_profile(dir + "/sim.h5");
}

// Domain 60: the five processes, the loadgen as the dyno's speed source; the
// logger's record follows the profile and equals the sim bit for bit.
TEST(Dynamometer, FiveProcessLockstepTracksTheImposedSpeedAndEqualsSim) {
  const std::string dir = temp_dir("dyno-run");
  const std::string scenario = dyno_scenario(dir);
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "60", "--report-only"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_follows_profile(dir + "/run.h5");
  if (HasFatalFailure()) return;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;
  expect_identical_loop_tables(dir + "/run.h5", dir + "/sim.h5", 6000);
}
