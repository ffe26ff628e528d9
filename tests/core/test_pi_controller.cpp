#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "drivebench/core/pi_controller.hpp"

using namespace drivebench::core;

TEST(PiController, ForwardEulerProportionalPlusIntegral) {
  PiController pi({2.0, 10.0, -100.0, 100.0, 0.0});
  const double dt = 0.01;
  for (int k = 0; k < 10; ++k) {
    // Integral seen at step k holds k periods of ki * e * dt.
    const double expected = 2.0 * 1.0 + 10.0 * 1.0 * dt * k;
    EXPECT_NEAR(pi.step(1.0, dt), expected, 1e-12) << "step " << k;
  }
  EXPECT_NEAR(pi.integral(), 10.0 * 0.01 * 10, 1e-12);
}

TEST(PiController, ClampingStopsWindupAndRecoversAtOnce) {
  PiController pi({0.5, 50.0, -2.0, 2.0, 0.0});
  for (int k = 0; k < 1000; ++k) EXPECT_LE(pi.step(10.0, 1e-3), 2.0);
  EXPECT_TRUE(pi.saturated());
  EXPECT_LE(pi.integral(), 2.0);  // an unclamped integrator would hold 500
  // The error reverses: the output must leave the upper limit on the first step.
  const double u = pi.step(-1.0, 1e-3);
  EXPECT_LT(u, 2.0);
  EXPECT_NEAR(u, -0.5 + pi.integral() + 50.0 * 1e-3 * 1.0, 0.06);  // state ~ limit, not 500
}

TEST(PiController, BackCalculationBoundsTheIntegral) {
  PiController pi({0.5, 50.0, -2.0, 2.0, 100.0});
  for (int k = 0; k < 5000; ++k) pi.step(10.0, 1e-3);
  // Equilibrium of dI/dt = ki e + kaw (u_max - kp e - I) = 0.
  const double i_eq = (50.0 * 10.0 + 100.0 * (2.0 - 0.5 * 10.0)) / 100.0;
  EXPECT_NEAR(pi.integral(), i_eq, 1e-6);
  int steps = 0;
  while (pi.step(-1.0, 1e-3) >= 2.0 && steps < 10000) ++steps;
  EXPECT_LT(steps, 100);  // leaves saturation within 0.1 s
}

TEST(PiController, SymmetricLowerLimitAndReset) {
  PiController pi({1.0, 100.0, -3.0, 3.0, 0.0});
  for (int k = 0; k < 100; ++k) pi.step(-10.0, 1e-3);
  EXPECT_DOUBLE_EQ(pi.output(), -3.0);
  EXPECT_GE(pi.integral(), -3.0);
  pi.reset();
  EXPECT_DOUBLE_EQ(pi.integral(), 0.0);
  EXPECT_DOUBLE_EQ(pi.step(0.0, 1e-3), 0.0);
}

TEST(PiController, SetLimitsAppliesImmediately) {
  PiController pi({1.0, 0.0, -10.0, 10.0, 0.0});
  EXPECT_DOUBLE_EQ(pi.step(5.0, 1e-3), 5.0);
  pi.set_limits(-1.0, 1.0);
  EXPECT_DOUBLE_EQ(pi.step(5.0, 1e-3), 1.0);
  EXPECT_THROW(pi.set_limits(1.0, -1.0), std::invalid_argument);
}

TEST(PiController, RejectsInvalidConfig) {
  EXPECT_THROW(PiController({-1.0, 0.0, -1.0, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(PiController({1.0, 0.0, 1.0, -1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(PiController({1.0, 0.0, -1.0, 1.0, -5.0}), std::invalid_argument);
}

// A feedback source change between two steps: the next output (plus the
// caller's feedforward on the feedback) is what the old feedback would have
// given, to within the one integration step of the new error.
TEST(PiController, TransferFeedbackKeepsTheCommandAcrossTheJump) {
  for (const double ff : {0.0, 2.0}) {
    SCOPED_TRACE(ff);
    PiController pi({0.5, 20.0, -100.0, 100.0, 0.0});
    const double ref = 100.0, from = 90.0, to = 96.0, dt = 1e-4;
    for (int k = 0; k < 50; ++k) pi.step(ref - from, dt);
    const double before = pi.step(ref - from, dt) + ff * from;
    pi.transfer_feedback(from, to, ff);
    const double after = pi.step(ref - to, dt) + ff * to;
    EXPECT_NEAR(after, before, 20.0 * 10.0 * dt + 1e-12);
    // Without the transfer the command jumps by (kp - ff) x 6.
    PiController raw({0.5, 20.0, -100.0, 100.0, 0.0});
    for (int k = 0; k < 51; ++k) raw.step(ref - from, dt);
    EXPECT_GT(std::abs(raw.step(ref - to, dt) + ff * to - before), 2.9);
  }
}

TEST(PiController, SetGainByNameChecksTheValue) {
  PiController pi({1.0, 2.0, -10.0, 10.0, 0.0});
  pi.set_gain("speed_kp", "speed_kp", 3.0);
  pi.set_gain("speed_ki", "speed_kp", 4.0);
  EXPECT_DOUBLE_EQ(pi.config().kp, 3.0);
  EXPECT_DOUBLE_EQ(pi.config().ki, 4.0);
  EXPECT_THROW(pi.set_gain("speed_ki", "speed_kp", -1.0), std::invalid_argument);
  EXPECT_DOUBLE_EQ(pi.config().ki, 4.0);
}
