#include <gtest/gtest.h>

#include "drivebench/core/characteristic.hpp"
#include "drivebench/core/types.hpp"

using namespace drivebench::core;

TEST(Characteristic, GridAndSummary) {
  CharacteristicRequest r;
  r.speed_from = 0.0;
  r.speed_to = rpm_to_rad_s(1490.0);
  r.speed_step = rpm_to_rad_s(100.0);
  const auto c = characteristic(MotorParameters{}, r);
  ASSERT_EQ(c.points.size(), 16u);  // 0, 100, ..., 1400, then the end point 1490
  EXPECT_NEAR(rad_s_to_rpm(c.points[14].speed), 1400.0, 1e-9);
  EXPECT_NEAR(rad_s_to_rpm(c.points.back().speed), 1490.0, 1e-9);
  EXPECT_NEAR(c.no_load_current, 1.03, 0.01);
  EXPECT_NEAR(rad_s_to_rpm(c.synchronous_speed), 1500.0, 1e-9);
  EXPECT_GT(c.breakdown_torque, c.starting_torque);
  EXPECT_GT(c.breakdown_speed, 0.0);
  EXPECT_LT(c.breakdown_speed, c.synchronous_speed);
  for (const auto& p : c.points) EXPECT_LE(p.torque, c.breakdown_torque + 1e-9);
  EXPECT_DOUBLE_EQ(c.points[0].torque, c.starting_torque);
}

TEST(Characteristic, RejectsBadRequests) {
  CharacteristicRequest r;
  r.speed_to = 100.0;
  r.speed_step = 0.0;
  EXPECT_THROW(characteristic(MotorParameters{}, r), std::invalid_argument);
  r.speed_step = 1.0;
  r.frequency = 0.0;
  EXPECT_THROW(characteristic(MotorParameters{}, r), std::invalid_argument);
  r.frequency = 50.0;
  r.speed_from = 200.0;
  EXPECT_THROW(characteristic(MotorParameters{}, r), std::invalid_argument);
  r.speed_from = 0.0;
  r.speed_step = 1e-5;
  EXPECT_THROW(characteristic(MotorParameters{}, r), std::invalid_argument);
}
