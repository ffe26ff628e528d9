// Acceptance of the estimator map on the emulated plant (not on synthetic signals): the
// MESOGI-FLL speed and slip estimates over the 400-1400 rpm x 0-2 N m grid,
// and the stator flux estimate with a 1 % current-sensor offset.
#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/estimator_map.hpp"
#include "drivebench/core/types.hpp"

using namespace drivebench::core;
using Kind = EstimatorConfig::Kind;

namespace {
const EstimatorScore& score(const EstimatorMapPoint& p, Kind kind) {
  for (const auto& s : p.scores)
    if (s.kind == kind) return s;
  throw std::logic_error("estimator not in the map");
}
}  // namespace

// The whole grid of README's table (30 points, ~1.5 s of plant time each).
TEST(EstimatorMap, MesogiWithin1PercentSpeedAnd5PercentSlipOverTheGrid) {
  EstimatorMapConfig c;
  const auto map = run_estimator_map(c);
  ASSERT_EQ(map.size(), 30u);
  for (const auto& p : map) {
    SCOPED_TRACE(testing::Message() << p.speed_rpm << " rpm, " << p.load << " N m");
    // The operating point is the requested one: the plant holds that load.
    EXPECT_NEAR(p.t_load, p.load, 0.01);
    EXPECT_GT(p.slip, 0.0);
    const auto& m = score(p, Kind::MesogiFll);
    EXPECT_TRUE(m.valid);
    EXPECT_LT(std::abs(m.speed_error_pct), 1.0);
    EXPECT_LT(std::abs(m.slip_error_pct), 5.0);
    EXPECT_LT(std::abs(m.flux_error_pct), 2.0);
  }
}

// The map shows the fixed-slip law's known defect (thesis eq. 3.11): at no load
// the true slip is ~0.13 %, so assuming 2 % reads about 1.9 % low; at 1 N m
// (true slip ~2 % at 800 rpm) it is close. MRAS is scored on the same signals.
TEST(EstimatorMap, FixedSlipLawIsWrongAtNoLoadAndTheMapSaysSo) {
  EstimatorMapConfig c;
  c.speeds_rpm = {800.0};
  c.loads = {0.0, 1.0};
  const auto map = run_estimator_map(c);
  const auto& idle = score(map[0], Kind::SogiFll);
  const auto& loaded = score(map[1], Kind::SogiFll);
  EXPECT_NEAR(idle.slip, 0.02, 1e-12);
  EXPECT_LT(idle.speed_error_pct, -1.5);
  EXPECT_NEAR(idle.speed_error_pct, 100.0 * (map[0].slip - 0.02) / (1.0 - map[0].slip), 0.1);
  EXPECT_LT(std::abs(loaded.speed_error_pct), std::abs(idle.speed_error_pct));
  for (const auto& p : map) {
    EXPECT_LT(std::abs(score(p, Kind::Mras).speed_error_pct), 1.0);
    EXPECT_FALSE(score(p, Kind::SogiFll).has_flux);
  }
}

// |psi_s| within 2 % of the plant's true stator flux in steady state
// with a 1 % current-sensor offset (of the rated peak current, +1 % on phase
// a, -1 % on phase b) injected by the plant's sensor model.
TEST(EstimatorMap, FluxWithin2PercentWithA1PercentCurrentSensorOffset) {
  EstimatorMapConfig c;
  c.estimators = {Kind::MesogiFll};
  const double offset = 0.01 * std::sqrt(2.0) * c.motor.rated_current;
  c.sensors.current[0].offset = offset;
  c.sensors.current[1].offset = -offset;
  for (double rpm : {400.0, 1400.0}) {
    for (double load : {0.0, 2.0}) {
      const auto p = run_estimator_point(c, rpm, load);
      const auto& s = p.scores.front();
      SCOPED_TRACE(testing::Message() << rpm << " rpm, " << load << " N m");
      EXPECT_LT(std::abs(s.flux_error_pct), 2.0);
      EXPECT_LT(s.flux_peak_error_pct, 2.0);  // at every sample of the window, not only on average
      EXPECT_LT(std::abs(s.speed_error_pct), 1.0);
      // The offset is really there: the ESOGI's DC estimate sees it on phase a.
      EXPECT_NEAR(s.dc_offset, offset, 0.1 * offset);
    }
  }
}

TEST(EstimatorMap, LoadBeyondWhatTheSupplyCanHoldIsRefused) {
  EstimatorMapConfig c;
  EXPECT_THROW(run_estimator_point(c, 400.0, 50.0), std::domain_error);
  EXPECT_THROW(run_estimator_point(c, -5.0, 1.0), std::invalid_argument);
  c.estimators.clear();
  EXPECT_THROW(run_estimator_point(c, 1000.0, 1.0), std::invalid_argument);
}
