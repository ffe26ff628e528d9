#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/core/sogi.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

namespace {
constexpr double kDt = 1e-4;  // 10 kHz
}  // namespace

TEST(SogiFll, LocksTo50HzThenFollowsStepTo55HzWithin200ms) {
  for (double f_init : {40.0, 60.0}) {  // from below and above: the FLL sign must converge both ways
    SogiFllConfig c = SogiFllConfig::table_4_2();
    c.f_init = f_init;
    SogiFll fll(c);
    double theta = 0.0, f = 0.0;
    for (int n = 0; n < 5000; ++n) {  // 0.5 s at 50 Hz
      theta += kTwoPi * 50.0 * kDt;
      f = fll.step(std::cos(theta), kDt).frequency;
    }
    EXPECT_NEAR(f, 50.0, 0.01) << "f_init " << f_init;
    for (int n = 0; n < 2000; ++n) {  // 0.2 s at 55 Hz, phase-continuous step
      theta += kTwoPi * 55.0 * kDt;
      f = fll.step(std::cos(theta), kDt).frequency;
    }
    EXPECT_NEAR(f, 55.0, 0.05) << "f_init " << f_init;
  }
}

TEST(SogiFll, QuadratureOutputsAccurateAt10kHz) {
  for (double fin : {5.0, 50.0, 100.0}) {
    SogiFllConfig c = SogiFllConfig::table_4_2();
    c.f_init = 1.1 * fin;
    SogiFll fll(c);
    const double amp = 2.0;
    double theta = 0.3, max_alpha_err = 0.0, max_beta_err = 0.0;
    const int n_total = static_cast<int>(std::lround(4.0 / kDt));
    const int n_period = static_cast<int>(std::lround(1.0 / (fin * kDt)));
    for (int n = 0; n < n_total; ++n) {
      theta += kTwoPi * fin * kDt;
      const auto o = fll.step(amp * std::cos(theta), kDt);
      if (n >= n_total - n_period) {
        // alpha in phase with the input, beta lagging 90 deg: cos(theta - pi/2) = sin(theta).
        max_alpha_err = std::max(max_alpha_err, std::abs(o.alpha - amp * std::cos(theta)));
        max_beta_err = std::max(max_beta_err, std::abs(o.beta - amp * std::sin(theta)));
      }
    }
    EXPECT_LT(max_alpha_err / amp, 0.005) << fin << " Hz";
    EXPECT_LT(max_beta_err / amp, 0.005) << fin << " Hz";
    EXPECT_NEAR(fll.omega() / kTwoPi, fin, 1e-3 * fin) << fin << " Hz";
  }
}

TEST(Sogi, PrewarpedTustinHasUnitGainAnd90DegAtCentreNearNyquist) {
  // At 1 kHz with 10 kHz sampling an unwarped discretisation is visibly off;
  // the pre-warped one is exact at the centre frequency.
  Sogi sogi(0.8);
  const double f = 1000.0, w = kTwoPi * f;
  double max_beta_err = 0.0;
  for (int n = 1; n <= 4000; ++n) {
    const double th = w * n * kDt;
    const auto ab = sogi.step(std::cos(th), w, kDt);
    if (n > 3900) max_beta_err = std::max(max_beta_err, std::abs(ab[1] - std::sin(th)));
  }
  EXPECT_LT(max_beta_err, 1e-6);
}

TEST(SogiFll, NonFiniteSamplesAreSkippedAndCounted) {
  SogiFll fll(SogiFllConfig::table_4_2());
  double theta = 0.0;
  std::uint32_t injected = 0;
  SogiFllOutput o;
  for (int n = 0; n < 6000; ++n) {
    theta += kTwoPi * 50.0 * kDt;
    double v = std::cos(theta);
    if (n % 97 == 0) {
      v = (n % 2 == 0) ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
      ++injected;
    }
    o = fll.step(v, kDt);
    ASSERT_TRUE(std::isfinite(o.alpha) && std::isfinite(o.beta) && std::isfinite(o.omega)) << n;
  }
  EXPECT_EQ(fll.rejected_samples(), injected);
  EXPECT_NEAR(o.frequency, 50.0, 0.02);
}

TEST(SogiFll, ZeroInputFreezesTheFrequency) {
  SogiFllConfig c = SogiFllConfig::table_4_2();
  c.f_init = 47.0;
  SogiFll fll(c);
  SogiFllOutput o;
  for (int n = 0; n < 2000; ++n) o = fll.step(0.0, kDt);
  EXPECT_TRUE(o.gated);
  EXPECT_DOUBLE_EQ(o.frequency, 47.0);
  c.min_amplitude = 0.0;  // even without gating the floor keeps it finite
  SogiFll ungated(c);
  for (int n = 0; n < 2000; ++n) o = ungated.step(0.0, kDt);
  EXPECT_TRUE(std::isfinite(o.frequency));
  EXPECT_NEAR(o.frequency, 47.0, 1e-9);
}

TEST(SogiFll, FrequencyStaysWithinClamps) {
  SogiFllConfig c = SogiFllConfig::table_4_2();
  c.f_min = 40.0;
  c.f_max = 60.0;
  SogiFll fll(c);
  double theta = 0.0, f = 0.0;
  for (int n = 0; n < 5000; ++n) {
    theta += kTwoPi * 90.0 * kDt;
    f = fll.step(std::cos(theta), kDt).frequency;
    ASSERT_LE(f, 60.0 + 1e-12);
    ASSERT_GE(f, 40.0 - 1e-12);
  }
  EXPECT_NEAR(f, 60.0, 1e-9);
}

TEST(SogiFll, InvalidConfigThrows) {
  SogiFllConfig c;
  c.k = 0.0;
  EXPECT_THROW(SogiFll{c}, std::invalid_argument);
  c = {};
  c.f_max = 0.1;
  EXPECT_THROW(SogiFll{c}, std::invalid_argument);
  c = {};
  c.f_init = 500.0;
  EXPECT_THROW(SogiFll{c}, std::invalid_argument);
}

// --- the SpeedEstimator built by make_speed_estimator (Kind::SogiFll) ---

namespace {
EstimatorConfig sogi_estimator_config() {
  return EstimatorConfig::table_4_2(EstimatorConfig::Kind::SogiFll);
}

/// Balanced set of peak amp at f (Hz); sequence +1 = a-b-c (forward), -1 = a-c-b.
Abc three_phase(double theta, double amp, int sequence) {
  const double s = sequence * kTwoPi / 3.0;
  return {amp * std::cos(theta), amp * std::cos(theta - s), amp * std::cos(theta + s)};
}

EstimatorOutput run(SpeedEstimator& est, double f, int sequence, double seconds, double& theta,
                    double speed_reference = 0.0) {
  EstimatorOutput o;
  const int n = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < n; ++i) {
    theta += kTwoPi * f * kDt;
    EstimatorInput in;
    in.i_abc = three_phase(theta, 1.5, sequence);
    in.speed_reference = speed_reference;
    o = est.step(in, kDt);
  }
  return o;
}
}  // namespace

TEST(SogiFllEstimator, FixedSlipSpeedLaw) {
  MotorParameters m;
  auto est = make_speed_estimator(sogi_estimator_config(), m);
  double theta = 0.0;
  const auto o = run(*est, 50.0, +1, 0.6, theta);
  ASSERT_TRUE(o.valid);
  EXPECT_EQ(o.direction, 1);
  EXPECT_NEAR(o.frequency, 50.0, 0.01);
  EXPECT_NEAR(o.omega_s, kTwoPi * 50.0, 0.05);
  // thesis eq. 3.11: N = (1 - s) 60 f / p = 0.98 * 60 * 50 / 2 = 1470 rpm
  EXPECT_NEAR(rad_s_to_rpm(o.omega_m), 1470.0, 0.5);
  EXPECT_DOUBLE_EQ(o.slip, 0.02);
}

TEST(SogiFllEstimator, DirectionFromPhaseSequence) {
  MotorParameters m;
  auto est = make_speed_estimator(sogi_estimator_config(), m);
  double theta = 0.0;
  auto o = run(*est, 30.0, -1, 0.6, theta);  // negative sequence: reverse rotation
  EXPECT_EQ(o.direction, -1);
  EXPECT_LT(o.omega_m, 0.0);
  EXPECT_NEAR(o.omega_m, -(0.98 * kTwoPi * 30.0 / 2.0), 0.05);
  o = run(*est, 30.0, +1, 0.3, theta);  // sequence reverses: forward again
  EXPECT_EQ(o.direction, 1);
  EXPECT_GT(o.omega_m, 0.0);
}

TEST(SogiFllEstimator, DirectionWorksOnEveryPhase) {
  MotorParameters m;
  for (int phase = 0; phase < 3; ++phase) {
    for (int seq : {+1, -1}) {
      auto c = sogi_estimator_config();
      c.phase = phase;
      auto est = make_speed_estimator(c, m);
      double theta = 0.0;
      EXPECT_EQ(run(*est, 50.0, seq, 0.3, theta).direction, seq) << "phase " << phase;
    }
  }
}

TEST(SogiFllEstimator, DirectionFromReferenceFollowsItsSign) {
  MotorParameters m;
  auto c = sogi_estimator_config();
  c.direction = EstimatorConfig::Direction::FromReference;
  auto est = make_speed_estimator(c, m);
  double theta = 0.0;
  // Signals say forward, reference says reverse: the thesis behaviour trusts the reference.
  auto o = run(*est, 50.0, +1, 0.3, theta, -100.0);
  EXPECT_EQ(o.direction, -1);
  EXPECT_LT(o.omega_m, 0.0);
}

TEST(SogiFllEstimator, RejectsNonFiniteSamplesAndStaysFinite) {
  MotorParameters m;
  auto est = make_speed_estimator(sogi_estimator_config(), m);
  double theta = 0.0;
  run(*est, 50.0, +1, 0.3, theta);
  EstimatorInput bad;
  bad.i_abc = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  auto o = est->step(bad, kDt);
  bad.i_abc = {0.0, std::numeric_limits<double>::infinity(), 0.0};  // other phases feed the direction
  o = est->step(bad, kDt);
  EXPECT_EQ(o.rejected_samples, 2u);
  o = run(*est, 50.0, +1, 0.1, theta);
  EXPECT_EQ(o.rejected_samples, 2u);
  EXPECT_TRUE(std::isfinite(o.omega_m));
  EXPECT_NEAR(o.frequency, 50.0, 0.05);
}

TEST(SogiFllEstimator, NotValidWithoutSignal) {
  MotorParameters m;
  auto est = make_speed_estimator(sogi_estimator_config(), m);
  EstimatorOutput o;
  for (int n = 0; n < 1000; ++n) o = est->step(EstimatorInput{}, kDt);
  EXPECT_FALSE(o.valid);
  EXPECT_TRUE(std::isfinite(o.omega_m));
}

TEST(SogiFllEstimator, BitReproducibleAfterReset) {
  MotorParameters m;
  auto est = make_speed_estimator(sogi_estimator_config(), m);
  double theta = 0.0;
  const auto first = run(*est, 43.0, +1, 0.25, theta);
  est->reset();
  theta = 0.0;
  const auto second = run(*est, 43.0, +1, 0.25, theta);
  EXPECT_EQ(first.omega_m, second.omega_m);
  EXPECT_EQ(first.i_filtered[1], second.i_filtered[1]);
}

TEST(SogiFllEstimator, InvalidConfigThrows) {
  MotorParameters m;
  auto c = sogi_estimator_config();
  c.phase = 3;
  EXPECT_THROW(make_speed_estimator(c, m), std::invalid_argument);
  c = sogi_estimator_config();
  c.fixed_slip = 1.0;
  EXPECT_THROW(make_speed_estimator(c, m), std::invalid_argument);
  c = sogi_estimator_config();
  c.f_min = -1.0;
  EXPECT_THROW(make_speed_estimator(c, m), std::invalid_argument);
}
