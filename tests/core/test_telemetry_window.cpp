#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/core/telemetry_window.hpp"

using namespace drivebench::core;

namespace {

TelemetrySample sample(std::uint64_t seq, double speed, double torque) {
  TelemetrySample s;
  s.seq = seq;
  s.sim_time = static_cast<double>(seq) * 1e-4;
  s.value.fill(std::numeric_limits<double>::quiet_NaN());
  s[TelemetrySignal::SpeedTrue] = speed;
  s[TelemetrySignal::TorqueTrue] = torque;
  s.psi_s = AlphaBeta{0.1 * static_cast<double>(seq), -0.2};
  s.faults = static_cast<std::uint32_t>(seq);
  return s;
}

}  // namespace

TEST(TelemetryWindow, MinMaxMeanAndSeqRangeOfTheWindow) {
  TelemetryWindow w;
  EXPECT_TRUE(w.empty());
  w.step(sample(10, 100.0, 1.0));
  w.step(sample(20, 130.0, -2.0));
  w.step(sample(35, 115.0, 4.0));
  const auto f = w.frame();
  EXPECT_EQ(f.samples, 3u);
  EXPECT_EQ(f.first_seq, 10u);
  EXPECT_EQ(f.last_seq, 35u);
  EXPECT_DOUBLE_EQ(f.sim_time, 35 * 1e-4);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].min, 100.0);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].max, 130.0);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].mean, 115.0);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::TorqueTrue].min, -2.0);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::TorqueTrue].max, 4.0);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::TorqueTrue].mean, 1.0);
  // The locus point and the fault bits are the last sample's.
  EXPECT_DOUBLE_EQ(f.psi_s[0], 3.5);
  EXPECT_DOUBLE_EQ(f.psi_s[1], -0.2);
  EXPECT_EQ(f.faults, 35u);
}

TEST(TelemetryWindow, SignalsWithoutValuesAreNaNAndLeftOut) {
  TelemetryWindow w;
  auto a = sample(1, 10.0, 0.0);
  auto b = sample(2, std::numeric_limits<double>::quiet_NaN(), 0.0);  // speed not delivered for this sample
  a[TelemetrySignal::VDc] = 560.0;
  w.step(a);
  w.step(b);
  const auto f = w.frame();
  EXPECT_EQ(f[TelemetrySignal::SpeedTrue].count, 1u);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].mean, 10.0);  // the NaN did not pull the mean
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::VDc].mean, 560.0);
  EXPECT_EQ(f[TelemetrySignal::Slip].count, 0u);
  EXPECT_TRUE(std::isnan(f[TelemetrySignal::Slip].min));
  EXPECT_TRUE(std::isnan(f[TelemetrySignal::Slip].mean));
}

TEST(TelemetryWindow, ResetStartsAFreshWindow) {
  TelemetryWindow w;
  w.step(sample(1, 1000.0, 50.0));
  w.reset();
  EXPECT_TRUE(w.empty());
  w.step(sample(7, 5.0, 1.0));
  const auto f = w.frame();
  EXPECT_EQ(f.samples, 1u);
  EXPECT_EQ(f.first_seq, 7u);
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].max, 5.0);  // the value before reset is gone
  EXPECT_DOUBLE_EQ(f[TelemetrySignal::SpeedTrue].min, 5.0);
}

TEST(TelemetryWindow, CurrentMagnitudeIsTheAmplitudeOfABalancedSet) {
  const double th = 0.3, amp = 2.5;
  const Abc i{amp * std::cos(th), amp * std::cos(th - kTwoPi / 3), amp * std::cos(th + kTwoPi / 3)};
  EXPECT_NEAR(current_magnitude(i), amp, 1e-12);
}
