#include <gtest/gtest.h>

#include "drivebench/core/scenario_player.hpp"

using namespace drivebench::core;

TEST(Profile, StepsHoldBetweenPoints) {
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Steps;
  s.points = {{0.0, 10.0}, {2.0, 20.0}, {4.0, 5.0}};
  Profile p(s);
  EXPECT_DOUBLE_EQ(p.target(-1.0), 10.0);
  EXPECT_DOUBLE_EQ(p.target(1.999), 10.0);
  EXPECT_DOUBLE_EQ(p.target(2.0), 20.0);
  EXPECT_DOUBLE_EQ(p.target(10.0), 5.0);
}

TEST(Profile, RampsInterpolate) {
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Ramps;
  s.points = {{0.0, 0.0}, {2.0, 20.0}};
  Profile p(s);
  EXPECT_DOUBLE_EQ(p.target(1.0), 10.0);
  EXPECT_DOUBLE_EQ(p.target(3.0), 20.0);
}

TEST(Profile, RateLimitBoundsTheSlope) {
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Steps;
  s.points = {{0.0, 0.0}, {1.0, 100.0}};
  s.rate_limit = 50.0;
  Profile p(s);
  const double dt = 1e-3;
  double prev = p.step(0.0, dt);
  double v = prev;
  for (int k = 1; k <= 3000; ++k) {
    v = p.step(k * dt, dt);
    EXPECT_LE(std::abs(v - prev), 50.0 * dt + 1e-12);
    prev = v;
  }
  EXPECT_NEAR(v, 100.0, 1e-9);  // 2 s after the step the limited ramp (2 s long) has arrived
}

TEST(Profile, RejectsNonIncreasingTimes) {
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Steps;
  s.points = {{0.0, 1.0}, {0.0, 2.0}};
  EXPECT_THROW(Profile{s}, std::invalid_argument);
}
