// Closed-loop sensorless DTC on the emulated bench (Plant, switching
// inverter, powder brake): MESOGI-FLL estimator with the rotor-flux fast
// path as the speed feedback, in the sim's step order (the controller gets
// the estimate of the previous step, the brake the load command of the
// previous step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/flux_estimator.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

namespace {

struct SensorlessRun {
  double min_rpm = 1e9, max_rpm = -1e9;  // true speed after the check time
  double mean_est_err_rpm = 0.0;          // mean |estimate - truth| after the check time (the scenario criterion)
  int samples = 0;
  std::uint32_t faults = 0;
};

SensorlessRun run(double blend_tau, double t_load_step, double t_end, double t_check) {
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  pc.protection.max_current = 12.0;
  Plant plant(pc);
  EstimatorConfig ec = EstimatorConfig::table_4_2();
  ec.speed_blend_tau = blend_tau;
  ec.fast_speed_tau = 0.001;
  auto est = make_speed_estimator(ec, pc.motor);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.max_current = 6.0;
  cc.dtc.speed_kp = 0.2;
  cc.dtc.speed_ki = 6.0;
  auto ctrl = make_drive_controller(cc, pc.motor);
  const double dt = 1e-4, ref = rpm_to_rad_s(1200.0);
  EstimatorOutput prev;
  double load_prev = 0.0;
  SensorlessRun r;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const PlantMeasurement m = plant.measure();
    const EstimatorInput ei = estimator_input(m);
    const EstimatorOutput e = est->step(ei, dt);
    const ControllerInput in = controller_input(m, ref, prev.omega_m);
    PlantInput pin;
    pin.inverter = ctrl->step(in, dt).command;
    pin.load_torque = load_prev;
    const double truth_now = plant.truth().omega_m;
    plant.step(pin, dt);
    if (t > t_check) {
      const double rpm = rad_s_to_rpm(plant.truth().omega_m);
      r.min_rpm = std::min(r.min_rpm, rpm);
      r.max_rpm = std::max(r.max_rpm, rpm);
      r.mean_est_err_rpm += std::abs(rad_s_to_rpm(e.omega_m - truth_now));
      ++r.samples;
    }
    prev = e;
    load_prev = t < t_load_step ? 0.5 : 1.0;
  }
  if (r.samples > 0) r.mean_est_err_rpm /= r.samples;
  r.faults = plant.measure().faults;
  return r;
}

}  // namespace

TEST(SensorlessDtc, HoldsSpeedThroughALoadStepWithTheFastPath) {
  // Start from rest (FLL at 50 Hz while the motor is at rest: the fast path
  // re-seeds it), 0.5 -> 1 N m brake step at 2 s (Fig. 4.14's first step).
  const SensorlessRun r = run(0.2, 2.0, 2.8, 1.5);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GT(r.min_rpm, 0.98 * 1200.0);
  EXPECT_LT(r.max_rpm, 1.02 * 1200.0);
  EXPECT_GT(r.samples, 10000);
  EXPECT_LT(r.mean_est_err_rpm, 24.0);  // 2 % of the reference
}

TEST(SensorlessDtc, ThesisEstimateAloneSwingsAtTheSameGains) {
  // The reason for the fast path: with the FLL-lagged estimate alone the same
  // loop leaves the 2 % band (it started in reverse and swung +-100 rpm).
  const SensorlessRun r = run(0.0, 2.0, 2.8, 1.5);
  EXPECT_TRUE(r.faults != 0u || r.min_rpm < 0.98 * 1200.0 || r.max_rpm > 1.02 * 1200.0);
}

TEST(RotorFluxSpeed, TracksTheRotorOfAnOpenLoopVfRunWithinOnePercent) {
  // Averaged inverter, balanced V/f voltages at 40 Hz (Table A.1 motor,
  // 1 N m brake): after 1.5 s the rotor-flux speed follows the true speed.
  PlantConfig pc;
  Plant plant(pc);
  RotorFluxSpeed fast(pc.motor, 0.002);
  const double dt = 1e-4, w = kTwoPi * 40.0, v = pc.motor.rated_flux() * w;
  double worst = 0.0, theta = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const PlantMeasurement m = plant.measure();
    const double est = fast.step(clarke(m.v_abc), clarke(m.i_abc), dt);
    const double ramp = std::min(1.0, k * dt / 0.5);  // soft start
    PlantInput pin;
    pin.inverter.enable = true;
    pin.inverter.kind = InverterCommand::Kind::Duty;
    theta += ramp * w * dt;
    for (int ph = 0; ph < 3; ++ph)
      pin.inverter.duty[ph] = 0.5 + ramp * v / 560.0 * std::cos(theta - ph * kTwoPi / 3.0);
    pin.load_torque = 1.0;
    const double truth = plant.truth().omega_m;
    plant.step(pin, dt);
    if (k * dt > 1.5) worst = std::max(worst, std::abs(est - truth));
  }
  EXPECT_TRUE(fast.valid());
  EXPECT_LT(worst, 0.01 * w / pc.motor.pole_pairs);
}
