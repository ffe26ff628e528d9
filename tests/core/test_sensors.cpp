#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/plant.hpp"
#include "drivebench/core/sensors.hpp"

using namespace drivebench::core;

namespace {
AlphaBeta rotating(double amp, double th) { return {amp * std::cos(th), amp * std::sin(th)}; }
}  // namespace

TEST(Sensors, IdealByDefault) {
  Sensors s{SensorConfig{}};
  EXPECT_FALSE(s.filtering());
  const AlphaBeta i(1.25, -0.5);
  const Abc v(100.0, -20.0, -80.0);
  const auto r = s.sample(i, v, 560.0);
  EXPECT_EQ(r.i_abc, inverse_clarke(i));  // bit-exact
  EXPECT_EQ(r.v_abc, v);
  EXPECT_EQ(r.vdc, 560.0);
}

TEST(Sensors, RejectsInvalidConfig) {
  SensorConfig c;
  c.current[1].adc_bits = 12;  // no range
  EXPECT_THROW(Sensors{c}, std::invalid_argument);
  c = SensorConfig{};
  c.voltage[0].noise_rms = -1.0;
  EXPECT_THROW(Sensors{c}, std::invalid_argument);
  c = SensorConfig{};
  c.harmonic_7 = std::nan("");
  EXPECT_THROW(Sensors{c}, std::invalid_argument);
  EXPECT_EQ(validate(SensorConfig{}).size(), 0u);
}

TEST(Sensors, GainAndOffsetPerPhase) {
  SensorConfig c;
  c.current[0].gain_error = 0.02;
  c.current[2].offset = 0.1;
  c.dc_voltage.gain_error = -0.01;
  Sensors s{c};
  const AlphaBeta i(2.0, 0.0);
  const Abc t = inverse_clarke(i);
  const auto r = s.sample(i, Abc::Zero(), 560.0);
  EXPECT_DOUBLE_EQ(r.i_abc[0], 1.02 * t[0]);
  EXPECT_DOUBLE_EQ(r.i_abc[1], t[1]);
  EXPECT_DOUBLE_EQ(r.i_abc[2], t[2] + 0.1);
  EXPECT_DOUBLE_EQ(r.vdc, 0.99 * 560.0);
}

TEST(Sensors, SeededWhiteNoiseIsRepeatableWithTheRightStatistics) {
  SensorConfig c;
  c.current[0].noise_rms = 0.05;
  c.current[0].offset = 0.2;
  Sensors a{c}, b{c};
  c.seed += 1;
  Sensors other{c};
  const int n = 20000;
  double sum = 0.0, sum2 = 0.0, lag1 = 0.0, prev = 0.0;
  int same_as_other = 0;
  for (int k = 0; k < n; ++k) {
    const double x = a.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0];
    ASSERT_EQ(x, b.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0]) << "same seed, sample " << k;
    same_as_other += x == other.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0];
    sum += x;
    sum2 += (x - 0.2) * (x - 0.2);
    lag1 += (x - 0.2) * (prev - 0.2);
    prev = x;
  }
  EXPECT_LT(same_as_other, 10);
  EXPECT_NEAR(sum / n, 0.2, 4.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.05 * 0.03);
  EXPECT_LT(std::fabs(lag1 / sum2), 0.03);  // white: no correlation between samples
  // reset() restarts the sequence.
  a.reset(Abc::Zero(), Abc::Zero(), 0.0);
  Sensors fresh{[] {
    SensorConfig f;
    f.current[0].noise_rms = 0.05;
    f.current[0].offset = 0.2;
    return f;
  }()};
  EXPECT_EQ(a.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0],
            fresh.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0]);
}

TEST(Sensors, AdcQuantisesAndClips) {
  SensorConfig c;
  c.voltage[0].adc_bits = 10;
  c.voltage[0].adc_range = 500.0;
  Sensors s{c};
  const double q = 1000.0 / 1024.0;
  for (double v = -700.0; v <= 700.0; v += 3.7) {
    const double m = s.sample(AlphaBeta::Zero(), Abc(v, 0.0, 0.0), 0.0).v_abc[0];
    EXPECT_NEAR(m / q, std::round(m / q), 1e-9);
    EXPECT_LE(std::fabs(m), 500.0 + 1e-9);
    if (std::fabs(v) < 500.0 - q) EXPECT_LE(std::fabs(m - v), 0.5 * q + 1e-9);
  }
}

TEST(Sensors, AntiAliasFilterIsFirstOrder) {
  SensorConfig c;
  c.current[0].filter_cutoff = 1000.0;
  Sensors s{c};
  ASSERT_TRUE(s.filtering());
  const double h = 1e-6, tau = 1.0 / (kTwoPi * 1000.0);
  // Step response: 1 - e^{-1} after one time constant.
  const int n = static_cast<int>(std::lround(tau / h));
  for (int k = 0; k < n; ++k) s.advance(AlphaBeta(1.0, 0.0), Abc::Zero(), 0.0, h);
  EXPECT_NEAR(s.sample(AlphaBeta(1.0, 0.0), Abc::Zero(), 0.0).i_abc[0], 1.0 - std::exp(-n * h / tau), 1e-9);
  // Sine at the cut-off: amplitude 1/sqrt(2) in steady state.
  s.reset(Abc::Zero(), Abc::Zero(), 0.0);
  double peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * h;
    s.advance(rotating(1.0, kTwoPi * 1000.0 * t), Abc::Zero(), 0.0, h);
    if (t > 0.01) peak = std::max(peak, s.sample(AlphaBeta::Zero(), Abc::Zero(), 0.0).i_abc[0]);
  }
  EXPECT_NEAR(peak, 1.0 / std::sqrt(2.0), 0.005);
}

TEST(Sensors, InjectedHarmonicsArePhaseLockedToTheCurrent) {
  SensorConfig c;
  c.harmonic_5 = 0.2;
  c.harmonic_7 = 0.15;
  c.harmonic_11 = 0.1;
  Sensors s{c};
  const double amp = 2.0, phi = 0.7;
  const int n = 2000;
  std::array<double, 12> re{}, im{};
  for (int k = 0; k < n; ++k) {
    const double th = kTwoPi * k / n;
    const Abc m = s.sample(rotating(amp, th + phi), Abc::Zero(), 0.0).i_abc;
    for (int h = 1; h < 12; ++h) {
      re[h] += m[0] * std::cos(h * th) * 2.0 / n;
      im[h] += m[0] * std::sin(h * th) * 2.0 / n;
    }
    // The three phases stay balanced (the harmonics have no zero sequence).
    EXPECT_NEAR(m.sum(), 0.0, 1e-12);
  }
  EXPECT_NEAR(std::hypot(re[1], im[1]), amp, 1e-9);
  EXPECT_NEAR(std::hypot(re[5], im[5]), 0.2 * amp, 1e-9);
  EXPECT_NEAR(std::hypot(re[7], im[7]), 0.15 * amp, 1e-9);
  EXPECT_NEAR(std::hypot(re[11], im[11]), 0.1 * amp, 1e-9);
  EXPECT_NEAR(std::hypot(re[3], im[3]), 0.0, 1e-9);
  // Phase-locked: the n-th harmonic of phase a is cos(n (theta + phi)).
  EXPECT_NEAR(std::atan2(-im[5], re[5]), wrap_angle(5.0 * phi), 1e-9);
  EXPECT_NEAR(std::atan2(-im[7], re[7]), wrap_angle(7.0 * phi), 1e-9);
}

TEST(Sensors, PlantMeasuresThroughTheSensorChain) {
  PlantConfig c;
  c.sensors.current[1].offset = 0.3;
  c.sensors.current[0].noise_rms = 0.01;
  Plant a{c}, b{c};
  PlantInput in;
  in.inverter.enable = true;
  for (int k = 0; k < 100; ++k) {
    in.inverter.duty = Abc(0.6, 0.45, 0.45);
    a.step(in, 1e-4);
    b.step(in, 1e-4);
    const auto ma = a.measure();
    ASSERT_EQ(ma.i_abc[0], b.measure().i_abc[0]);  // seeded: repeatable
    const Abc truth = inverse_clarke(a.truth().i_s);
    EXPECT_NEAR(ma.i_abc[1], truth[1] + 0.3, 1e-12);
    EXPECT_NEAR(ma.i_abc[0], truth[0], 0.06);
  }
  EXPECT_NE(a.measure().i_abc[0], inverse_clarke(a.truth().i_s)[0]);
}
