// Closed-loop V/f on the emulated bench (Plant, averaged inverter, powder
// brake, encoder feedback): the thesis' variable-speed test (Fig. 3.8) and a
// reversal (Fig. 3.7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/speed_estimator.hpp"
#include "drivebench/core/vf_controller.hpp"

using namespace drivebench::core;

namespace {

struct Window {
  double t0, t1, ref_rpm;
  double min_rpm = 1e9, max_rpm = -1e9;
  int samples = 0;
};

struct RunResult {
  double max_current_after_start = 0.0;  ///< peak |i_s| after the first 0.5 s, A
  std::uint32_t faults = 0;
};

RunResult run_vf(const std::function<double(double)>& ref_rpm, double t_end, double brake_nm,
                 std::vector<Window>& windows, ControllerConfig cfg = ControllerConfig{}) {
  PlantConfig pc;
  Plant plant(pc);
  auto ctrl = make_drive_controller(cfg, pc.motor);
  const double dt = 1e-4;
  RunResult r;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const PlantMeasurement m = plant.measure();
    const ControllerInput in = controller_input(m, rpm_to_rad_s(ref_rpm(t)), m.encoder_speed);
    PlantInput pin;
    pin.inverter = ctrl->step(in, dt).command;
    pin.load_torque = brake_nm;
    plant.step(pin, dt);
    const PlantTruth tr = plant.truth();
    const double rpm = rad_s_to_rpm(tr.omega_m);
    for (auto& w : windows)
      if (tr.t > w.t0 && tr.t <= w.t1) {
        w.min_rpm = std::min(w.min_rpm, rpm);
        w.max_rpm = std::max(w.max_rpm, rpm);
        ++w.samples;
      }
    if (tr.t > 0.5) r.max_current_after_start = std::max(r.max_current_after_start, tr.i_s.norm());
  }
  r.faults = plant.measure().faults;
  return r;
}

}  // namespace

TEST(VfClosedLoop, ThesisVariableSpeedStepsTrackWithin2Percent) {
  // Fig. 3.8: 1200 / 1400 / 1000 rpm at 0 / 2 / 4 s, 1 N m brake, encoder feedback.
  auto ref = [](double t) { return t < 2.0 ? 1200.0 : (t < 4.0 ? 1400.0 : 1000.0); };
  std::vector<Window> w{{1.5, 2.0, 1200.0}, {3.5, 4.0, 1400.0}, {5.5, 6.0, 1000.0}};
  const RunResult r = run_vf(ref, 6.0, 1.0, w);
  EXPECT_EQ(r.faults, 0u);
  for (const auto& x : w) {
    EXPECT_GE(x.samples, 4999);
    EXPECT_GT(x.min_rpm, 0.98 * x.ref_rpm) << "window ending " << x.t1;
    EXPECT_LT(x.max_rpm, 1.02 * x.ref_rpm) << "window ending " << x.t1;
  }
  EXPECT_LT(r.max_current_after_start, 5.0);
}

TEST(VfClosedLoop, ReversalThroughZeroSpeed) {
  // Fig. 3.7: 1000 -> -1000 rpm at 1.5 s, lightly braked.
  auto ref = [](double t) { return t < 1.5 ? 1000.0 : -1000.0; };
  std::vector<Window> w{{1.0, 1.5, 1000.0}, {2.8, 3.3, -1000.0}};
  const RunResult r = run_vf(ref, 3.3, 0.5, w);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GE(w[1].samples, 4999);
  EXPECT_GT(w[0].min_rpm, 980.0);
  EXPECT_LT(w[0].max_rpm, 1020.0);
  EXPECT_GT(w[1].min_rpm, -1020.0);
  EXPECT_LT(w[1].max_rpm, -980.0);
}

TEST(VfAdaptiveSlipLimit, BoundsPredictedCurrentAtReducedSpeed) {
  // Thesis 3.6.2.4 (Fig. 3.14: ~5 A at 700 rpm): a slip limit fixed for rated
  // conditions allows about twice the rated current at reduced speed. With a
  // saturated speed PI at 700 rpm the fixed limit commands a slip whose
  // steady-state current exceeds 2 x rated; the adaptive limit does not.
  // (On the emulated bench with encoder feedback the brake stalls the motor
  // before this current is reached, so the check is on the operating point.)
  const MotorParameters m;
  const double rated_peak = std::sqrt(2.0) * m.rated_current;
  // Slip range 3 x rated slip pulsation (still below breakdown), as a
  // rated-speed tuning would allow.
  ControllerConfig fixed_cfg;
  fixed_cfg.vf.max_slip_pulsation = 2.0 * default_max_slip_pulsation(m);
  ControllerConfig adaptive_cfg = fixed_cfg;
  fixed_cfg.vf.adaptive_slip_limit = false;
  VfController fixed(fixed_cfg, m), adaptive(adaptive_cfg, m);
  ControllerInput in;
  in.speed_feedback = rpm_to_rad_s(700.0);
  in.speed_reference = rpm_to_rad_s(1400.0);
  ControllerOutput of, oa;
  for (int k = 0; k < 10; ++k) of = fixed.step(in, 1e-4), oa = adaptive.step(in, 1e-4);
  const double i_fixed = adaptive.predicted_current(of.omega_s, of.slip_pulsation, of.voltage_amplitude);
  const double i_adapt = adaptive.predicted_current(oa.omega_s, oa.slip_pulsation, oa.voltage_amplitude);
  EXPECT_GT(i_fixed, 2.0 * rated_peak);
  EXPECT_LE(i_adapt, adaptive.current_limit() * (1.0 + 1e-6));
  EXPECT_GT(i_adapt, 0.99 * adaptive.current_limit());  // the limit is used, not over-restricted
  EXPECT_LT(oa.slip_pulsation, of.slip_pulsation);
}

TEST(VfAdaptiveSlipLimit, PredictedCurrentMatchesThePlant) {
  // The equivalent-circuit prediction the limit relies on, checked against
  // the emulated motor in steady state (1000 rpm, 1 N m brake).
  PlantConfig pc;
  Plant plant(pc);
  VfController c(ControllerConfig{}, pc.motor);
  ControllerOutput out;
  for (int k = 0; k < 15000; ++k) {
    const PlantMeasurement m = plant.measure();
    ControllerInput in;
    in.speed_reference = rpm_to_rad_s(1000.0);
    in.speed_feedback = m.encoder_speed;
    in.v_dc = m.v_dc;
    out = c.step(in, 1e-4);
    PlantInput pin;
    pin.inverter = out.command;
    pin.load_torque = 1.0;
    plant.step(pin, 1e-4);
  }
  const double predicted = c.predicted_current(out.omega_s, out.slip_pulsation, out.voltage_amplitude);
  EXPECT_NEAR(predicted, plant.truth().i_s.norm(), 0.05 * predicted);
}

// The SOGI-FLL estimator's slip law beside a V/f drive on the encoder at
// reduced speed under load (the thesis' 3.6.2.4 limit): the fixed slip (2 % of
// the stator frequency) misjudges the slip there, the torque-and-flux law
// (eq. 4.17-4.22 on the one phase's current and voltage) follows the truth.
TEST(SogiFllSlipLaw, TorqueFluxFollowsTheSpeedWhereTheFixedSlipDoesNot) {
  auto mean_error = [](EstimatorConfig::SlipLaw law) {
    PlantConfig pc;
    Plant plant(pc);
    VfController c(ControllerConfig{}, pc.motor);
    EstimatorConfig ec;
    ec.slip_law = law;
    auto est = make_speed_estimator(ec, pc.motor);
    double err = 0.0, truth = 0.0;
    int n = 0;
    for (int k = 0; k < 40000; ++k) {
      const PlantMeasurement m = plant.measure();
      const EstimatorInput ei = estimator_input(m);
      const auto e = est->step(ei, 1e-4);
      ControllerInput in;
      in.speed_reference = rpm_to_rad_s(300.0);
      in.speed_feedback = m.encoder_speed;
      in.v_dc = m.v_dc;
      PlantInput pin;
      pin.inverter = c.step(in, 1e-4).command;
      pin.load_torque = 1.5;
      plant.step(pin, 1e-4);
      if (k >= 30000) {  // the last second, in steady state
        err += std::abs(e.omega_m - plant.truth().omega_m);
        truth += std::abs(plant.truth().omega_m);
        ++n;
      }
    }
    EXPECT_GT(truth / n, rpm_to_rad_s(250.0)) << "the drive did not reach its speed";
    return err / truth;
  };
  const double fixed = mean_error(EstimatorConfig::SlipLaw::Fixed);
  const double torque_flux = mean_error(EstimatorConfig::SlipLaw::TorqueFlux);
  // Measured: 5.6 % with the fixed slip, 0.11 % with torque and flux.
  EXPECT_LT(torque_flux, 0.01) << "fixed slip: " << fixed;
  EXPECT_GT(fixed, 0.03) << "torque_flux: " << torque_flux;
}
