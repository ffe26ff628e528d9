// controller: fault-reaction keys: on_missing_estimate,
// estimate_timeout_steps, measurement_timeout_steps -- parsed into
// ScenarioConfig::fault_reaction, bad values refused naming the key.
#include <gtest/gtest.h>

#include "scenario_fixture.hpp"

using namespace drivebench;
using cfgtest::ScenarioFiles;

namespace {
class FaultReactionKeys : public ScenarioFiles {};
}  // namespace

TEST_F(FaultReactionKeys, ParseAndDefault) {
  const auto s = load("controller:\n  feedback: estimator\n  on_missing_estimate: encoder\n  estimate_timeout_steps: 7\n  measurement_timeout_steps: 9\n");
  EXPECT_TRUE(s.fault_reaction.estimator_feedback);
  EXPECT_EQ(s.fault_reaction.on_missing_estimate, core::FaultReactionConfig::OnMissingEstimate::Encoder);
  EXPECT_EQ(s.fault_reaction.estimate_timeout_steps, 7);
  EXPECT_EQ(s.fault_reaction.measurement_timeout_steps, 9);
  const auto d = load("");
  const core::FaultReactionConfig def;
  EXPECT_FALSE(d.fault_reaction.estimator_feedback);
  EXPECT_EQ(d.fault_reaction.on_missing_estimate, core::FaultReactionConfig::OnMissingEstimate::Disable);
  EXPECT_EQ(d.fault_reaction.estimate_timeout_steps, def.estimate_timeout_steps);
  EXPECT_EQ(d.fault_reaction.measurement_timeout_steps, def.measurement_timeout_steps);
  EXPECT_EQ(load("controller:\n  feedback: estimator\n").fault_reaction.on_missing_estimate, core::FaultReactionConfig::OnMissingEstimate::Disable);
}

TEST_F(FaultReactionKeys, BadValuesNameTheKeyAndTheReason) {
  auto expect = [](const std::string& msg, const std::string& key, const std::string& reason) {
    EXPECT_NE(msg.find("scenario.yaml: " + key + ": "), std::string::npos) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  };
  expect(error_of("controller:\n  feedback: estimator\n  on_missing_estimate: coast\n"), "controller.on_missing_estimate", "disable");
  expect(error_of("controller:\n  on_missing_estimate: encoder\n"), "controller.on_missing_estimate", "applies only with feedback: estimator");
  expect(error_of("controller:\n  estimate_timeout_steps: 0\n"), "controller.estimate_timeout_steps", "out of range");
  expect(error_of("controller:\n  estimate_timeout_steps: soon\n"), "controller.estimate_timeout_steps", "must be an integer");
  expect(error_of("controller:\n  measurement_timeout_steps: -3\n"), "controller.measurement_timeout_steps", "out of range");
  expect(error_of("controller:\n  measurment_timeout_steps: 3\n"), "controller.measurment_timeout_steps", "");
}
