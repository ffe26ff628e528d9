// DC rejection of a rotating alpha-beta signal (dc_rejection.hpp) and its use
// on the MESOGI-FLL estimator's input (EstimatorConfig::offset_rejection).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/dc_rejection.hpp"

using namespace drivebench::core;

namespace {
AlphaBeta rotating(double amplitude, double w, double t) { return amplitude * AlphaBeta(std::cos(w * t), std::sin(w * t)); }
}  // namespace

TEST(DcRejection, RecoversAConstantOffsetUnderARotatingVectorAtLowFrequency) {
  // 2 A at 5 Hz (the 150 rpm region) plus a 0.1 A-class offset on each axis.
  DcRejection r;
  const double w = kTwoPi * 5.0, dt = 1e-4;
  const AlphaBeta offset(0.0667, -0.1155);
  double worst_late = 0.0;
  for (int k = 0; k < 40000; ++k) {  // 4 s; wf = 0.1 w = 3.1 rad/s
    const double t = k * dt;
    const auto o = r.step({rotating(2.0, w, t) + offset, w, true}, dt);
    if (t > 3.0) worst_late = std::max(worst_late, (o.dc - offset).norm());
  }
  // Within 2 % of the offset, and no fundamental leaking into it (a plain
  // low-pass at this cut-off would ripple 2 A x 3.1 / 31 = 0.2 A).
  EXPECT_LT(worst_late, 0.02 * offset.norm());
}

TEST(DcRejection, HoldsWhileNotAdaptingOrBelowTheMinimumRotation) {
  DcRejection r;
  const double dt = 1e-4;
  // Magnetisation: a real DC current at standstill must not be learnt.
  for (int k = 0; k < 5000; ++k) {
    const auto o = r.step({AlphaBeta(1.4, 0.0), 0.0, true}, dt);
    EXPECT_FALSE(o.adapting);
  }
  EXPECT_EQ(r.dc().norm(), 0.0);
  // The caller's adapt = false (FLL not locked) also holds it.
  for (int k = 0; k < 5000; ++k) r.step({rotating(2.0, 100.0, k * dt) + AlphaBeta(0.5, 0.5), 100.0, false}, dt);
  EXPECT_EQ(r.dc().norm(), 0.0);
  // And a learnt estimate is kept (and still subtracted) while held.
  for (int k = 0; k < 30000; ++k) r.step({rotating(2.0, 100.0, k * dt) + AlphaBeta(0.5, 0.5), 100.0, true}, dt);
  const AlphaBeta learnt = r.dc();
  EXPECT_NEAR(learnt[0], 0.5, 0.02);
  const auto held = r.step({AlphaBeta(3.0, 3.0), 0.0, true}, dt);
  EXPECT_EQ(held.dc, learnt);
  EXPECT_EQ(held.ac, AlphaBeta(3.0, 3.0) - learnt);
  r.reset();
  EXPECT_EQ(r.dc().norm(), 0.0);
}

TEST(DcRejection, RefusesBadConfig) {
  DcRejectionConfig c;
  c.ratio = 0.0;
  EXPECT_THROW(DcRejection{c}, std::invalid_argument);
  c = {};
  c.min_rotation = -1.0;
  EXPECT_THROW(DcRejection{c}, std::invalid_argument);
}

#include "drivebench/core/plant.hpp"
#include "drivebench/core/speed_estimator.hpp"

namespace {
/// Peak-to-peak of the MESOGI-FLL fast-path estimate (% of the true speed) on
/// an open-loop V/f run at 20 Hz with 0.1 A current-sensor offsets (0.5 % of
/// a 20 A full scale), over 2.5-3.5 s.
struct Ripple {
  double pp_percent;    ///< peak-to-peak of the estimate, % of the true speed
  double last_error;    ///< |estimate - truth| at the end, % of the true speed
};
Ripple fast_path_ripple(double offset_rejection) {
  PlantConfig pc;
  pc.sensors.current[0].offset = 0.1;
  pc.sensors.current[1].offset = -0.1;
  pc.sensors.current[2].offset = 0.1;
  Plant plant(pc);
  EstimatorConfig ec = EstimatorConfig::table_4_2();
  ec.speed_blend_tau = 0.2;
  ec.fast_speed_tau = 0.001;
  ec.offset_rejection = offset_rejection;
  auto est = make_speed_estimator(ec, pc.motor);
  const double dt = 1e-4, w = kTwoPi * 20.0, v = pc.motor.rated_flux() * w + 15.0;
  double theta = 0.0, lo = 1e9, hi = -1e9, truth = 0.0, last = 0.0;
  for (int k = 0; k < 35000; ++k) {
    const PlantMeasurement m = plant.measure();
    const EstimatorInput ei = estimator_input(m);
    const double e = est->step(ei, dt).omega_m;
    const double ramp = std::min(1.0, k * dt / 0.5);
    PlantInput pin;
    pin.inverter.enable = true;
    pin.inverter.kind = InverterCommand::Kind::Duty;
    theta += ramp * w * dt;
    for (int ph = 0; ph < 3; ++ph) pin.inverter.duty[ph] = 0.5 + ramp * v / 560.0 * std::cos(theta - ph * kTwoPi / 3.0);
    pin.load_torque = 1.0;
    plant.step(pin, dt);
    if (k * dt > 2.5) {
      lo = std::min(lo, e);
      hi = std::max(hi, e);
      truth = plant.truth().omega_m;
      last = e;
    }
  }
  return {100.0 * (hi - lo) / truth, 100.0 * std::abs(last - truth) / truth};
}
}  // namespace

TEST(DcRejection, RemovesTheFastPathRippleOfA01ACurrentOffset) {
  const Ripple off = fast_path_ripple(0.0);
  const Ripple on = fast_path_ripple(kTwoPi * 2.0);
  const double without = off.pp_percent, with = on.pp_percent;
  std::printf("fast-path ripple with 0.1 A offsets: %.2f %% p-p without, %.2f %% with offset rejection\n", without, with);
  EXPECT_GT(without, 5.0);  // the defect: the off-centre flux circle wobbles at 20 Hz
  EXPECT_LT(with, 1.0);
  EXPECT_LT(on.last_error, 1.0);  // and it still follows the rotor (not a frozen output)
}
