// Thesis Table 4.3 reproduced at 10 kHz (see THESIS-NOTES.md): SOGI-FLL shows
// the defects the thesis reports, MESOGI-FLL removes them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivebench/core/fll_bench.hpp"
#include "drivebench/core/thd.hpp"
#include "drivebench/core/types.hpp"

using namespace drivebench::core;
using Est = FllBenchConfig::Estimator;

TEST(Thd, KnownSignal) {
  const double fs = 10000.0, f1 = 50.0;
  std::vector<double> x;
  for (int n = 0; n < 2000; ++n) {  // 10 periods
    const double th = kTwoPi * f1 * n / fs;
    x.push_back(0.5 + 2.0 * std::cos(th + 0.3) + 0.2 * std::cos(3 * th) + 0.1 * std::sin(7 * th));
  }
  const auto h = harmonic_content(x, fs, f1);
  EXPECT_NEAR(h.fundamental, 2.0, 1e-9);
  EXPECT_NEAR(h.dc, 0.5, 1e-9);
  EXPECT_NEAR(h.thd, std::sqrt(0.04 + 0.01) / 2.0, 1e-9);
  EXPECT_NEAR(thd(x, fs, f1, 5), 0.1, 1e-9);  // orders above 5 left out
}

TEST(FllBench, InputMatchesTable43) {
  // The thesis' input THD 26.93 % for cases 1 and 3 and DC 10 % for cases 2 and 3.
  const auto r1 = run_fll_bench(table43_case(1, Est::SogiFll));
  const auto r2 = run_fll_bench(table43_case(2, Est::SogiFll));
  EXPECT_NEAR(r1.input_thd, 26.93, 0.01);
  EXPECT_NEAR(r2.input_dc, 10.0, 0.01);
  EXPECT_EQ(r1.window_periods, 33);
}

TEST(FllBench, SogiFllShowsTheThesisDefects) {
  for (int cs = 1; cs <= 3; ++cs) {
    const auto r = run_fll_bench(table43_case(cs, Est::SogiFll));
    const bool harmonics = cs != 2, dc = cs != 1;
    if (dc) {
      EXPECT_GT(r.beta_dc, 5.0) << "case " << cs;  // thesis 7 %; theory k * 0.1 / 1 = 8 %
      EXPECT_LT(r.beta_dc, 10.0) << "case " << cs;
    } else {
      EXPECT_LT(r.beta_dc, 0.01) << "case " << cs;
    }
    if (harmonics) {
      EXPECT_GT(r.alpha_thd, 2.0) << "case " << cs;  // thesis 3.33 / 3.4 %
      EXPECT_LT(r.alpha_thd, 5.0) << "case " << cs;
    }
    // Ripple = max |f - f1| over the steady-state window (the issue's
    // definition; docs/estimators.md). Thesis 0.4 / 0.565 / 0.56 Hz.
    EXPECT_GT(r.ripple, 0.25) << "case " << cs;
    EXPECT_LT(r.ripple, 1.0) << "case " << cs;
    EXPECT_NEAR(r.mean_frequency, 55.0, 0.05) << "case " << cs;  // ripple, but no bias
  }
}

// The thesis gives the harmonics' amplitudes, not their phases, and the
// SOGI-FLL's harmonic ripple depends on them: the 5th and the 7th both beat
// with the fundamental at 6 f1 in e * beta, adding or cancelling. Table 4.3's
// cases use the sine form (MATLAB's sine sources); the all-cosine form, which
// this bench used before, is the same signal with the 7th and 11th inverted
// (phase (1 - h) pi / 2) and gives about half the ripple, below the band.
TEST(FllBench, SogiFllHarmonicRippleDependsOnTheHarmonicPhases) {
  auto cosine = table43_case(1, Est::SogiFll);
  for (auto& h : cosine.harmonics) h.phase = (1 - h.order) * kPi / 2.0;
  const auto rs = run_fll_bench(table43_case(1, Est::SogiFll));
  const auto rc = run_fll_bench(cosine);
  EXPECT_NEAR(rc.input_thd, rs.input_thd, 1e-6);  // same harmonic content
  EXPECT_NEAR(rc.alpha_thd, rs.alpha_thd, 0.05);   // the SOGI filters each harmonic alike
  EXPECT_LT(rc.ripple, 0.25);
  EXPECT_GT(rs.ripple, 1.5 * rc.ripple);
  // MESOGI-FLL cancels the harmonics whatever their phase.
  cosine.estimator = Est::MesogiFll;
  EXPECT_LT(run_fll_bench(cosine).ripple, 0.06);
}

TEST(FllBench, MesogiFllRemovesTheDefectsAndSettlesWithin200ms) {
  for (int cs = 1; cs <= 3; ++cs) {
    const auto r = run_fll_bench(table43_case(cs, Est::MesogiFll));
    EXPECT_LT(r.alpha_thd, 0.5) << "case " << cs;
    EXPECT_LT(r.beta_thd, 0.5) << "case " << cs;
    EXPECT_LT(r.alpha_dc, 0.5) << "case " << cs;
    EXPECT_LT(r.beta_dc, 0.5) << "case " << cs;
    EXPECT_LT(r.ripple, 0.06) << "case " << cs;
    EXPECT_TRUE(r.settled) << "case " << cs;
    EXPECT_LT(r.settling_time, 0.2) << "case " << cs;
  }
}

TEST(FllBench, MesogiFllRobustToNoiseAndAnUnmodelledHarmonic) {
  auto c = table43_case(3, Est::MesogiFll);
  c.noise = 0.01;
  c.harmonics.push_back({13, 0.05});  // no unit at the 13th
  const auto r = run_fll_bench(c);
  EXPECT_LT(r.alpha_thd, 0.5);
  EXPECT_LT(r.beta_dc, 0.5);
  EXPECT_LT(r.ripple, 0.1);
  EXPECT_LT(r.settling_time, 0.2);
  // Same seed, same doubles.
  const auto again = run_fll_bench(c);
  EXPECT_EQ(r.ripple, again.ripple);
  EXPECT_EQ(r.alpha_thd, again.alpha_thd);
}

TEST(FllBench, InvalidConfigThrows) {
  FllBenchConfig c;
  c.t_end = c.t_step + 0.1;  // shorter than steady_delay
  EXPECT_THROW(run_fll_bench(c), std::invalid_argument);
  c = {};
  c.f1 = 6000.0;
  EXPECT_THROW(run_fll_bench(c), std::invalid_argument);
  EXPECT_THROW(table43_case(4, Est::SogiFll), std::invalid_argument);
}
