#include <gtest/gtest.h>

#include "drivebench/config/config.hpp"

using namespace drivebench;

static std::string scenario(const char* name) { return std::string(DRIVEBENCH_SOURCE_DIR) + "/config/scenarios/" + name; }

TEST(ScenarioLoading, DefaultScenarioLoads) {
  const auto s = config::load_scenario(scenario("vf-speed-steps.yaml"));
  EXPECT_EQ(s.steps(), 60000u);
  EXPECT_DOUBLE_EQ(s.plant.motor.Rs, 12.5);
  EXPECT_EQ(s.controller.kind, core::ControllerConfig::Kind::Vf);
}

