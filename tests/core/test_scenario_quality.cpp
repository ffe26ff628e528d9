// Torque ripple, current THD and switching frequency against signals whose
// values are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "drivebench/core/scenario_quality.hpp"

using namespace drivebench::core;

namespace {
constexpr double kDt = 1e-4;
constexpr double kPi = std::numbers::pi;
}  // namespace

TEST(TorqueRipple, SquareWaveOnStepsAndRampsGivesItsAmplitude) {
  // +-0.25 N m square wave at 500 Hz (20 samples per period, whole periods per 20 ms block)
  // on a 1 -> 2 N m load step at a block boundary: pp = 0.5, RMS deviation = 0.25.
  std::vector<double> te;
  for (int k = 0; k < 10000; ++k) {
    const double base = k < 5000 ? 1.0 : 2.0;
    te.push_back(base + ((k / 10) % 2 == 0 ? 0.25 : -0.25));
  }
  const auto r = torque_ripple(te, kDt);
  EXPECT_EQ(r.blocks, 50u);
  EXPECT_NEAR(r.peak_to_peak, 0.5, 1e-12);
  EXPECT_NEAR(r.rms, 0.25, 1e-12);

  // A slow ramp (0.5 N m/s, 0.01 N m across a block) barely counts.
  std::vector<double> ramp(te.size());
  for (std::size_t k = 0; k < te.size(); ++k) ramp[k] = te[k] + 0.5 * static_cast<double>(k) * kDt;
  const auto q = torque_ripple(ramp, kDt);
  EXPECT_NEAR(q.peak_to_peak, 0.5, 0.011);
  EXPECT_NEAR(q.rms, 0.25, 0.001);
}

TEST(TorqueRipple, SineAndTooShortAndBadInput) {
  std::vector<double> te;
  for (int k = 0; k < 4000; ++k) te.push_back(3.0 + 0.2 * std::sin(2 * kPi * 1000.0 * k * kDt));
  const auto r = torque_ripple(te, kDt);
  EXPECT_NEAR(r.rms, 0.2 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(r.peak_to_peak, 2 * 0.2 * std::sin(2 * kPi * 2 / 10.0), 1e-9);  // sampled peaks, 10 samples per period
  EXPECT_EQ(torque_ripple(std::vector<double>(100, 1.0), kDt).blocks, 0u);
  EXPECT_THROW(torque_ripple(te, 0.0), std::invalid_argument);
  EXPECT_THROW(torque_ripple(te, kDt, 1e-5), std::invalid_argument);
}

TEST(CurrentDistortion, BalancedCurrentWithFifthAndSeventh) {
  // 2 A at 37.3 Hz (not a whole number of samples per period), 5th harmonic
  // (negative sequence) 0.2 p.u., 7th (positive) 0.15 p.u.: THD 0.25.
  const double f = 37.3, w = 2 * kPi * f;
  std::vector<double> ia, ib;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kDt;
    ia.push_back(2.0 * std::cos(w * t) + 0.4 * std::cos(5 * w * t) + 0.3 * std::cos(7 * w * t));
    ib.push_back(2.0 * std::sin(w * t) - 0.4 * std::sin(5 * w * t) + 0.3 * std::sin(7 * w * t));
  }
  const auto d = current_distortion(ia, ib, kDt, 1.0);
  EXPECT_NEAR(d.frequency, f, 0.01);
  EXPECT_NEAR(d.fundamental, 2.0, 0.01);
  EXPECT_NEAR(d.thd, 0.25, 0.005);
  EXPECT_LE(d.window, 1.0);
  EXPECT_GT(d.window, 1.0 - 1.0 / f);

  // A pure sine has none; reversed rotation gives the same (unsigned) frequency.
  std::vector<double> sa, sb;
  for (int k = 0; k < 10000; ++k) {
    sa.push_back(std::cos(w * k * kDt));
    sb.push_back(-std::sin(w * k * kDt));
  }
  const auto p = current_distortion(sa, sb, kDt);
  EXPECT_NEAR(p.frequency, f, 0.01);
  EXPECT_LT(p.thd, 0.005);
}

TEST(CurrentDistortion, NotMeasurableAtStandstillOrWithoutCurrent) {
  EXPECT_LT(current_distortion(std::vector<double>(5000, 1.5), std::vector<double>(5000, 0.0), kDt).thd, 0.0);  // DC
  EXPECT_LT(current_distortion(std::vector<double>(5000, 0.0), std::vector<double>(5000, 0.0), kDt).thd, 0.0);  // no current
  EXPECT_LT(current_distortion(std::vector<double>(2, 1.0), std::vector<double>(2, 0.0), kDt).thd, 0.0);        // too short
}

TEST(SwitchingCounter, SwitchingStatesCountCommutations) {
  // Leg a toggles every step, leg b every other step, leg c never: 1 s enabled.
  SwitchingCounter c;
  double commutations = 0;
  SwitchingSample s;
  s.enable = true;
  s.switching_states = true;
  for (int k = 0; k < 10000; ++k) {
    const auto a = static_cast<std::uint8_t>(k % 2), b = static_cast<std::uint8_t>((k / 2) % 2);
    if (k > 0) commutations += (a != s.switches[0]) + (b != s.switches[1]);
    s.switches = {a, b, 1};
    c.step(s, kDt);
  }
  EXPECT_NEAR(c.enabled_time(), 1.0, 1e-9);
  // Each device switches on once per two commutations of its leg.
  EXPECT_NEAR(c.average_frequency(), commutations / 2.0 / 3.0 / 1.0, 1e-9);
  EXPECT_NEAR(c.average_frequency(), (9999 + 4999) / 6.0, 1e-9);
}

TEST(SwitchingCounter, DutyCyclesAndDisabledSteps) {
  SwitchingCounter c;
  SwitchingSample s;
  s.duty = {0.5, 0.3, 0.9};
  for (int k = 0; k < 1000; ++k) {
    s.enable = k % 2 == 0;  // disabled steps neither switch nor count as time
    c.step(s, kDt);
  }
  EXPECT_NEAR(c.enabled_time(), 0.05, 1e-12);
  EXPECT_NEAR(c.average_frequency(), 1.0 / kDt, 1e-6);  // carrier at the control rate
  c.reset();
  EXPECT_EQ(c.average_frequency(), 0.0);
  s.enable = true;
  s.duty = {0.5, 1.0, 0.0};  // two legs clamped (flat-top / bottom)
  for (int k = 0; k < 300; ++k) c.step(s, kDt);
  EXPECT_NEAR(c.average_frequency(), 1.0 / kDt / 3.0, 1e-6);
}
