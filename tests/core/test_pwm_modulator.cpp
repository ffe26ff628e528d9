#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/pwm_modulator.hpp"

using namespace drivebench::core;

namespace {
Abc balanced(double v, double theta) {
  return {v * std::cos(theta), v * std::cos(theta - kTwoPi / 3.0), v * std::cos(theta + kTwoPi / 3.0)};
}
// Fundamental (peak) of v_ab over one electrical period sampled at n points.
double line_fundamental(double v, double vdc, PwmMode mode, int n = 720) {
  double re = 0.0, im = 0.0;
  for (int k = 0; k < n; ++k) {
    const double th = kTwoPi * k / n;
    const Abc vph = phase_voltages_from_duty(modulate(balanced(v, th), vdc, mode), vdc);
    const double vab = vph[0] - vph[1];
    re += vab * std::cos(th);
    im += vab * std::sin(th);
  }
  return 2.0 * std::hypot(re, im) / n;
}
}  // namespace

TEST(PwmModulator, DutiesStayInUnitIntervalUpToOvermodulation) {
  const double vdc = 560.0;
  for (double frac : {0.1, 0.5, 0.99, 1.0, 1.3, 2.0}) {
    for (int k = 0; k < 360; ++k) {
      const Abc v = balanced(frac * vdc / kSqrt3, kTwoPi * k / 360.0);
      for (PwmMode mode : {PwmMode::Sine, PwmMode::SpaceVector}) {
        const Abc d = modulate(v, vdc, mode);
        EXPECT_GE(d.minCoeff(), 0.0);
        EXPECT_LE(d.maxCoeff(), 1.0);
      }
    }
  }
}

TEST(PwmModulator, SpaceVectorReproducesReferenceUpToLinearLimit) {
  const double vdc = 560.0;
  const double v = linear_voltage_limit(vdc, PwmMode::SpaceVector);
  EXPECT_NEAR(v, 323.316, 1e-3);
  for (int k = 0; k < 360; ++k) {
    const Abc ref = balanced(v, kTwoPi * k / 360.0);
    const Abc got = phase_voltages_from_duty(modulate(ref, vdc, PwmMode::SpaceVector), vdc);
    EXPECT_LT((got - ref).cwiseAbs().maxCoeff(), 1e-9);
  }
  // Line-to-line fundamental is sqrt(3) times the phase peak: Vdc at the limit.
  EXPECT_NEAR(line_fundamental(v, vdc, PwmMode::SpaceVector), kSqrt3 * v, 1e-6);
  EXPECT_NEAR(line_fundamental(v, vdc, PwmMode::SpaceVector), vdc, 1e-3);
}

TEST(PwmModulator, SinePwmClipsAboveHalfVdc) {
  const double vdc = 560.0;
  const double half = linear_voltage_limit(vdc, PwmMode::Sine);
  EXPECT_DOUBLE_EQ(half, 280.0);
  EXPECT_NEAR(line_fundamental(0.9 * half, vdc, PwmMode::Sine), kSqrt3 * 0.9 * half, 1e-6);
  // At the SVPWM limit plain sine PWM saturates and loses fundamental.
  const double v = vdc / kSqrt3;
  EXPECT_LT(line_fundamental(v, vdc, PwmMode::Sine), 0.99 * kSqrt3 * v);
  // Sine duties have no zero-sequence term.
  const Abc d = modulate(balanced(100.0, 0.3), vdc, PwmMode::Sine);
  EXPECT_NEAR(d.mean(), 0.5, 1e-12);
}
