#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "drivebench/core/operator_reference.hpp"

using namespace drivebench::core;

// The operator takes the speed reference over (drivebench ref, the dashboard):
// from the reference in force, ramped in simulated time, then held exactly.
TEST(OperatorSpeedReference, RampsFromTheReferenceInForceAndHolds) {
  OperatorSpeedReference op;
  const double dt = 1e-3;
  for (int k = 0; k < 100; ++k) EXPECT_EQ(op.step(50.0 + k, dt), 50.0 + k) << "the scenario's until a set-point";
  EXPECT_FALSE(op.active());
  op.set_ramp(100.0);  // rad/s^2: 0.1 rad/s per step
  op.set_speed(160.0);
  EXPECT_TRUE(op.active());
  double prev = 149.0;  // the last scenario value
  int below = 0;
  for (int k = 0; k < 1000; ++k) {
    if (k == 10) op.set_ramp(0.0);  // staged for the next set-point: this ramp goes on
    const double v = op.step(1e6, dt);  // the scenario's value no longer matters
    EXPECT_LE(v - prev, 100.0 * dt + 1e-12);
    EXPECT_GE(v, prev);
    if (v < 160.0) ++below;
    prev = v;
  }
  EXPECT_EQ(prev, 160.0) << "held exactly at the set-point";
  EXPECT_NEAR(below, 109, 1);  // 11 rad/s at 0.1 rad/s per step
  op.set_speed(-20.0);         // staged ramp 0: a step
  EXPECT_EQ(op.step(0.0, dt), -20.0);
  EXPECT_THROW(op.set_speed(std::nan("")), std::invalid_argument);
  EXPECT_THROW(op.set_ramp(-1.0), std::invalid_argument);
  op.reset();
  EXPECT_FALSE(op.active());
  EXPECT_EQ(op.step(7.0, dt), 7.0);
}
