// drivebench identify against a plant process over DDS: the
// identification run sees only the topics; the identified motor file must
// match the plant's parameters and be good enough for sensorless DTC.
// Domains 62-65.
#include <gtest/gtest.h>

#include <filesystem>

#include "drivebench/config/config.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

void expect_within(double identified, double truth, double rel, const char* what) {
  EXPECT_NEAR(identified, truth, rel * truth) << what << ": identified " << identified << ", true " << truth;
}

/// One rotating identification run of the emulated thesis bench (noisy
/// 12-bit sensors), shared by the tests that use its result.
struct Identified {
  std::string dir, motor_file;
  ProcessResult result;
};
const Identified& identified() {
  static const Identified id = [] {
    Identified r;
    r.dir = temp_dir("identify-rotating");
    const std::string scenario = scenario_variant_of("commissioning.yaml", r.dir, "commissioning", {});
    r.motor_file = r.dir + "/identified.yaml";
    r.result = run_process({bin("drivebench"), "identify", "--config", scenario, "--launch-plant", "--plant-domain", "62", "--out", r.motor_file});
    return r;
  }();
  return id;
}

}  // namespace

TEST(Identify, RotatingRunOverDdsFindsThePlantsParameters) {
  const auto& id = identified();
  ASSERT_EQ(id.result.exit_code, 0) << id.result.output;
  EXPECT_NE(id.result.output.find("T-circuit fit"), std::string::npos) << id.result.output;
  EXPECT_NE(id.result.output.find("deceleration test"), std::string::npos) << id.result.output;
  const core::MotorParameters truth = config::load_motor(source("config/motors/thesis-classic.yaml"));
  const core::MotorParameters m = config::load_motor(id.motor_file);  // the file loads as a motor
  expect_within(m.Rs, truth.Rs, 0.03, "Rs");
  expect_within(m.Rr, truth.Rr, 0.03, "Rr");
  expect_within(m.Ls, truth.Ls, 0.03, "Ls");
  expect_within(m.Lr, truth.Lr, 0.03, "Lr");
  expect_within(m.M, truth.M, 0.03, "M");
  expect_within(m.J, truth.J, 0.03, "J");
  expect_within(m.Cf, truth.Cf, 0.03, "Cf");
  EXPECT_EQ(m.pole_pairs, truth.pole_pairs);
  EXPECT_EQ(m.name, "thesis-classic-identified");
}

TEST(Identify, IdentifiedMotorPassesTheSensorlessDtcLoadStepScenario) {
  const auto& id = identified();
  ASSERT_EQ(id.result.exit_code, 0) << id.result.output;
  const std::string dir = temp_dir("identify-dtc");
  const std::string scenario =
      scenario_variant_of("dtc-load-steps.yaml", dir, "dtc-identified", {{"controller:\n  type: dtc", "controller:\n  motor: " + id.motor_file + "\n  type: dtc"}});
  const auto s = config::load_scenario(scenario);
  ASSERT_NE(s.controller_motor.Rr, s.plant.motor.Rr);  // the controller really runs on the identified values
  const auto r = run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", dir + "/run.h5"});
  EXPECT_EQ(r.exit_code, 0) << r.output;  // 6 when a criterion fails
  EXPECT_NE(r.output.find("criteria (speed band 2.00 % after 1.00 s): PASS"), std::string::npos) << r.output;
}

TEST(Identify, StandstillRunOnTheIrsSetKeepsTheRotorStill) {
  const std::string dir = temp_dir("identify-standstill");
  const std::string scenario = scenario_variant_of("commissioning.yaml", dir, "standstill",
                                                   {{"motor: ../motors/thesis-classic.yaml", "motor: ../motors/thesis-irs.yaml"},
                                                    {"duration: 16.0", "duration: 8.5"},
                                                    {"injection_frequencies: [2, 10, 50]", "injection_frequencies: [1, 3, 10, 50]"}});
  const std::string out = dir + "/irs.yaml";
  const auto r = run_process({bin("drivebench"), "identify", "--config", scenario, "--launch-plant", "--plant-domain", "63", "--standstill",
                              "--out", out, "--name", "irs-standstill"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("standstill run"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("no-load test "), std::string::npos) << r.output;  // never turned
  const core::MotorParameters truth = config::load_motor(source("config/motors/thesis-irs.yaml"));
  const core::MotorParameters m = config::load_motor(out);
  EXPECT_EQ(m.name, "irs-standstill");
  expect_within(m.Rs, truth.Rs, 0.03, "Rs");
  expect_within(m.Rr, truth.Rr, 0.03, "Rr");
  expect_within(m.Ls, truth.Ls, 0.03, "Ls");
  expect_within(m.M, truth.M, 0.03, "M");
  EXPECT_EQ(m.J, truth.J);  // not identified at standstill: the nameplate motor's values
}

TEST(Identify, SpeedLimitAbortsTheRunWithTheInverterDisabled) {
  const std::string dir = temp_dir("identify-abort");
  const std::string scenario = scenario_variant_of("commissioning.yaml", dir, "abort",
                                                   {{"max_speed_rpm: 1700", "max_speed_rpm: 900"}, {"duration: 16.0", "duration: 8.0"}});
  const std::string out = dir + "/never.yaml";
  const auto r = run_process({bin("drivebench"), "identify", "--config", scenario, "--launch-plant", "--plant-domain", "64", "--out", out});
  EXPECT_EQ(r.exit_code, 5) << r.output;
  EXPECT_NE(r.output.find("aborted, inverter disabled"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max_speed"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // The plant was asked to end early rather than run out its 8 s.
  EXPECT_NE(read_file(dir + "/identify-plant.log").find("run ended on request"), std::string::npos);
}

TEST(Identify, BadCommissioningConfigAndMissingPlantAreClearErrors) {
  const std::string dir = temp_dir("identify-bad");
  const std::string bad = scenario_variant_of("commissioning.yaml", dir, "bad", {{"dc_time: 1.0", "dc_time: -1"}});
  auto r = run_process({bin("drivebench"), "identify", "--config", bad, "--plant-domain", "65"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("commissioning.dc_time"), std::string::npos) << r.output;

  const std::string lonely = scenario_variant_of("commissioning.yaml", dir, "lonely", {});
  r = run_process({bin("drivebench"), "identify", "--config", lonely, "--plant-domain", "65", "--ready-timeout", "2"});
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("no plant answered"), std::string::npos) << r.output;
}
