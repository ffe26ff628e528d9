#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/core/esogi.hpp"
#include "drivebench/core/mesogi_fll.hpp"

using namespace drivebench::core;

namespace {
constexpr double kDt = 1e-4;
}

TEST(Esogi, BetaIsDcFreeAndDcIsEstimated) {
  Esogi esogi(0.8, kTwoPi * 30.0);
  Sogi plain(0.8);
  const double w = kTwoPi * 50.0;
  double max_beta_err = 0.0, plain_beta_mean = 0.0;
  EsogiOutput o;
  const int n_total = 10000, n_last = 200;  // 1 s, last 10 periods
  for (int n = 1; n <= n_total; ++n) {
    const double th = w * n * kDt;
    const double v = std::cos(th) + 0.3;
    o = esogi.step(v, w, kDt);
    const auto p = plain.step(v, w, kDt);
    if (n > n_total - n_last) {
      max_beta_err = std::max(max_beta_err, std::abs(o.beta - std::sin(th)));
      plain_beta_mean += p[1] / n_last;
    }
  }
  EXPECT_NEAR(o.dc, 0.3, 1e-6);
  EXPECT_LT(max_beta_err, 1e-6);
  EXPECT_NEAR(plain_beta_mean, 0.8 * 0.3, 1e-3);  // the defect the ESOGI removes: DC gain k in beta
}

TEST(MesogiFll, ExtractsFundamentalAndHarmonicsWithDecoupling) {
  MesogiFllConfig c;
  c.f_init = 47.0;
  MesogiFll m(c);
  double theta = 0.0, max_alpha_err = 0.0, max_h5_err = 0.0, max_h11_err = 0.0;
  MesogiFllOutput o;
  for (int n = 0; n < 10000; ++n) {
    theta += kTwoPi * 50.0 * kDt;
    const double v = std::cos(theta) + 0.2 * std::cos(5 * theta) + 0.15 * std::cos(7 * theta) +
                     0.1 * std::cos(11 * theta) + 0.1;
    o = m.step(v, kDt);
    if (n >= 9800) {
      max_alpha_err = std::max(max_alpha_err, std::abs(o.alpha - std::cos(theta)));
      max_h5_err = std::max(max_h5_err, std::abs(m.harmonic_alpha(0) - 0.2 * std::cos(5 * theta)));
      max_h11_err = std::max(max_h11_err, std::abs(m.harmonic_alpha(2) - 0.1 * std::cos(11 * theta)));
    }
  }
  EXPECT_NEAR(o.frequency, 50.0, 1e-4);
  EXPECT_NEAR(o.dc, 0.1, 1e-4);
  EXPECT_LT(max_alpha_err, 1e-4);
  EXPECT_LT(max_h5_err, 1e-4);
  EXPECT_LT(max_h11_err, 1e-4);
}

TEST(MesogiFll, NoHarmonicUnitsBehavesLikeEsogiFll) {
  MesogiFllConfig c;
  c.harmonics.clear();
  c.f_init = 60.0;
  MesogiFll m(c);
  double theta = 0.0;
  MesogiFllOutput o;
  for (int n = 0; n < 5000; ++n) {
    theta += kTwoPi * 50.0 * kDt;
    o = m.step(2.0 * std::cos(theta) + 0.2, kDt);
  }
  EXPECT_NEAR(o.frequency, 50.0, 1e-3);
  EXPECT_NEAR(o.amplitude, 2.0, 1e-3);
}

TEST(MesogiFll, NonFiniteSamplesSkippedAndZeroInputFrozen) {
  MesogiFll m;
  double theta = 0.0;
  MesogiFllOutput o;
  for (int n = 0; n < 6000; ++n) {
    theta += kTwoPi * 52.0 * kDt;
    o = m.step(n % 101 == 0 ? std::numeric_limits<double>::quiet_NaN() : std::cos(theta), kDt);
    ASSERT_TRUE(std::isfinite(o.omega) && std::isfinite(o.alpha));
  }
  EXPECT_EQ(m.rejected_samples(), 60u);
  EXPECT_NEAR(o.frequency, 52.0, 0.02);
  MesogiFll z;
  for (int n = 0; n < 2000; ++n) o = z.step(0.0, kDt);
  EXPECT_TRUE(o.gated);
  EXPECT_DOUBLE_EQ(o.frequency, 50.0);
}

TEST(MesogiFll, InvalidConfigThrows) {
  MesogiFllConfig c;
  c.harmonics = {5, 5};
  EXPECT_THROW(MesogiFll{c}, std::invalid_argument);
  c.harmonics = {1};
  EXPECT_THROW(MesogiFll{c}, std::invalid_argument);
  c = {};
  c.omega_f = 0.0;
  EXPECT_THROW(MesogiFll{c}, std::invalid_argument);
}

TEST(MesogiFll, HarmonicUnitsAboveNyquistAreSwitchedOff) {
  // 200 Hz at 4 kHz sampling: the 11th (2.2 kHz) is above Nyquist, the 7th (1.4 kHz) is not.
  MesogiFllConfig c;
  c.f_init = 190.0;
  c.f_max = 250.0;
  MesogiFll m(c);
  const double dt = 1.0 / 4000.0;
  double theta = 0.0;
  MesogiFllOutput o;
  for (int n = 0; n < 4000; ++n) {
    theta += kTwoPi * 200.0 * dt;
    o = m.step(std::cos(theta) + 0.1 * std::cos(7 * theta), dt);
  }
  EXPECT_TRUE(m.harmonic_active(1));
  EXPECT_FALSE(m.harmonic_active(2));
  EXPECT_NEAR(o.frequency, 200.0, 0.01);
  EXPECT_NEAR(o.amplitude, 1.0, 1e-3);
}
