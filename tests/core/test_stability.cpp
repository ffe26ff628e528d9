#include <gtest/gtest.h>

#include <stdexcept>

#include "drivebench/core/speed_loop_stability.hpp"

using namespace drivebench::core;

TEST(SpeedLoopStability, PolesAreRootsOfEquation313) {
  const SpeedLoopModel m;
  const double kp = 0.0024, ki = 0.0001;
  const auto a = characteristic_polynomial(m, kp, ki);
  EXPECT_DOUBLE_EQ(a[1], m.J * m.gamma + m.Cf);
  for (const auto& s : speed_loop_poles(m, kp, ki)) {
    const auto v = ((a[0] * s + a[1]) * s + a[2]) * s + a[3];
    EXPECT_LT(std::abs(v), 1e-9 * (std::abs(a[3]) + 1e-6));
  }
  // Vieta: the poles sum to -a2/a3.
  const auto p = speed_loop_poles(m, kp, ki);
  EXPECT_NEAR((p[0] + p[1] + p[2]).real(), -a[1] / a[0], 1e-9);
}

TEST(SpeedLoopStability, ThesisClaimKi00001StableOverKpRange) {
  StabilityQuery q;  // defaults: ki = 0.0001, kp in [0.001, 10], Gamma = 50
  q.kp_min = 0.0010001;
  q.kp_max = 9.999;
  const auto r = analyse_speed_loop(q);
  EXPECT_TRUE(r.stable_over_kp_range);
  EXPECT_TRUE(r.stable);
  for (const auto& pt : r.kp_sweep) EXPECT_LT(pt.max_real_pole, 0.0) << "kp " << pt.kp;
}

TEST(SpeedLoopStability, ThesisClaimKp00024StableBelowKi016) {
  const SpeedLoopModel m;
  const double routh = routh_max_ki(m, 0.0024);
  EXPECT_NEAR(routh, 0.161, 0.0005);
  EXPECT_TRUE(speed_loop_stable(m, 0.0024, 0.15));
  EXPECT_FALSE(speed_loop_stable(m, 0.0024, 0.17));
  // Bisection on the eigenvalues and the Routh closed form agree.
  EXPECT_NEAR(bisection_max_ki(m, 0.0024), routh, 1e-7 * routh);
}

TEST(SpeedLoopStability, BoundaryAgreesOverTheKpRange) {
  StabilityQuery q;
  q.points = 15;
  const auto r = analyse_speed_loop(q);
  ASSERT_EQ(r.boundary.size(), 15u);
  for (const auto& b : r.boundary) EXPECT_NEAR(b.ki_max_bisection, b.ki_max_routh, 1e-6 * b.ki_max_routh) << b.kp;
  // The boundary grows with kp (a1 grows).
  EXPECT_GT(r.boundary.back().ki_max_routh, r.boundary.front().ki_max_routh);
  // ki sweep at kp = 0.0024 crosses the boundary between 1e-6 and 1.
  EXPECT_TRUE(r.ki_sweep.front().stable);
  EXPECT_FALSE(r.ki_sweep.back().stable);
}

TEST(SpeedLoopStability, RejectsBadQuery) {
  StabilityQuery q;
  q.points = 1;
  EXPECT_THROW(analyse_speed_loop(q), std::invalid_argument);
  q = StabilityQuery{};
  q.kp_min = 0.0;
  EXPECT_THROW(analyse_speed_loop(q), std::invalid_argument);
  q = StabilityQuery{};
  q.model.J = 0.0;
  EXPECT_THROW(analyse_speed_loop(q), std::invalid_argument);
}
