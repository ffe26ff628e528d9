#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/induction_motor.hpp"

using namespace drivebench::core;

namespace {

AlphaBeta supply(double v_rms, double f, double t) {
  const double w = kTwoPi * f, a = std::sqrt(2.0) * v_rms;
  return {a * std::cos(w * t), a * std::sin(w * t)};
}

}  // namespace

TEST(EquivalentCircuit, ThesisNoLoadCurrentAndRatedTorque) {
  EquivalentCircuit ec{MotorParameters{}};
  const auto no_load = ec.at_speed(230.0, 50.0, rpm_to_rad_s(1500.0));
  EXPECT_NEAR(no_load.current_rms, 1.03, 0.01);
  EXPECT_NEAR(no_load.torque, 0.0, 1e-12);
  const auto rated = ec.at_speed(230.0, 50.0, rpm_to_rad_s(1420.0));
  EXPECT_NEAR(rated.torque, 3.8, 0.1);
  EXPECT_GT(rated.efficiency, 0.5);
  EXPECT_LT(rated.efficiency, 1.0);
  EXPECT_GT(rated.power_factor, 0.3);
  EXPECT_LT(rated.power_factor, 1.0);
}

TEST(EquivalentCircuit, PowerFlowBalances) {
  EquivalentCircuit ec{MotorParameters{}};
  for (double rpm : {0.0, 300.0, 1000.0, 1420.0, 1499.0, 1600.0}) {
    const auto op = ec.at_speed(230.0, 50.0, rpm_to_rad_s(rpm));
    // Input = copper (both resistances, from the two branch currents) + friction + shaft output.
    EXPECT_NEAR(op.input_power, op.copper_losses + op.friction_losses + op.output_power,
                1e-9 * std::fabs(op.input_power))
        << rpm << " rpm";
  }
  // Above synchronous speed the machine generates.
  const auto gen = ec.at_speed(230.0, 50.0, rpm_to_rad_s(1600.0));
  EXPECT_LT(gen.torque, 0.0);
  EXPECT_LT(gen.input_power, 0.0);
}

TEST(EquivalentCircuit, SpeedForLoadInvertsTheTorqueCurve) {
  EquivalentCircuit ec{MotorParameters{}};
  const double w = ec.speed_for_load(230.0, 50.0, 3.0);
  EXPECT_NEAR(ec.at_speed(230.0, 50.0, w).shaft_torque, 3.0, 1e-9);
  EXPECT_GT(w, ec.breakdown_speed(230.0, 50.0));
  const double tmax = ec.at_speed(230.0, 50.0, ec.breakdown_speed(230.0, 50.0)).torque;
  EXPECT_THROW(ec.speed_for_load(230.0, 50.0, tmax * 1.01), std::domain_error);
}

// Acceptance test: the dynamic alpha-beta model, held at each speed
// (dynamometer) with an ideal 230 V / 50 Hz supply, settles to the
// equivalent-circuit torque and RMS current within 0.5 % from 0 to 1490 rpm.
TEST(EquivalentCircuit, DynamicModelAtImposedSpeedAgreesWithinHalfPercent) {
  const MotorParameters params;
  EquivalentCircuit ec{params};
  const double f = 50.0, v = 230.0, h = 50e-6;
  const int per_period = static_cast<int>(std::lround(1.0 / (f * h)));  // 400 samples
  const int settle_periods = 40;                                        // 0.8 s
  double worst_t = 0.0, worst_i = 0.0;
  for (double rpm = 0.0; rpm <= 1490.0 + 1e-9; rpm += 10.0) {
    InductionMotor m{params};
    InductionMotorState x;
    x.omega_m = rpm_to_rad_s(rpm);
    m.set_state(x);
    m.set_speed_held(true);
    double t = 0.0, te_sum = 0.0, ia2_sum = 0.0;
    for (int period = 0; period < settle_periods + 1; ++period) {
      for (int k = 0; k < per_period; ++k) {
        m.integrate(supply(v, f, t), supply(v, f, t + 0.5 * h), supply(v, f, t + h), 0.0, h);
        t += h;
        if (period == settle_periods) {
          te_sum += m.torque();
          ia2_sum += m.stator_current()[0] * m.stator_current()[0];  // i_a = i_alpha (amplitude-invariant)
        }
      }
    }
    const double te = te_sum / per_period, i_rms = std::sqrt(ia2_sum / per_period);
    const auto op = ec.at_speed(v, f, rpm_to_rad_s(rpm));
    const double et = std::fabs(te - op.torque) / std::fabs(op.torque);
    const double ei = std::fabs(i_rms - op.current_rms) / op.current_rms;
    EXPECT_LT(et, 0.005) << rpm << " rpm: dynamic " << te << " N m, circuit " << op.torque;
    EXPECT_LT(ei, 0.005) << rpm << " rpm: dynamic " << i_rms << " A, circuit " << op.current_rms;
    worst_t = std::max(worst_t, et);
    worst_i = std::max(worst_i, ei);
  }
  RecordProperty("worst_torque_error", std::to_string(worst_t));
  RecordProperty("worst_current_error", std::to_string(worst_i));
  std::printf("worst relative error: torque %.2e, current %.2e\n", worst_t, worst_i);
}
