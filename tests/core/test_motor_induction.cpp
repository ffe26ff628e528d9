#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/induction_motor.hpp"

using namespace drivebench::core;

namespace {

// Balanced positive-sequence supply, amplitude-invariant alpha-beta: |v| = phase peak.
AlphaBeta supply(double v_rms, double f, double t) {
  const double w = kTwoPi * f, a = std::sqrt(2.0) * v_rms;
  return {a * std::cos(w * t), a * std::sin(w * t)};
}

// RK4 sub-steps with the exact supply at t, t + h/2, t + h.
void run(InductionMotor& m, double v_rms, double f, double t0, double t1, double h, double t_load = 0.0) {
  const long n = std::lround((t1 - t0) / h);
  for (long k = 0; k < n; ++k) {
    const double t = t0 + k * h;
    m.integrate(supply(v_rms, f, t), supply(v_rms, f, t + 0.5 * h), supply(v_rms, f, t + h), t_load, h);
  }
}

}  // namespace

TEST(InductionMotor, RejectsInvalidParameters) {
  MotorParameters p;
  p.Rs = -1.0;
  try {
    InductionMotor m(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Rs"), std::string::npos) << e.what();
  }
}

TEST(InductionMotor, DirectOnLineStartReachesNearSynchronousSpeed) {
  InductionMotor m{MotorParameters{}};
  const double h = 25e-6;
  run(m, 230.0, 50.0, 0.0, 1.0, h);
  const double w_sync = kTwoPi * 50.0 / 2.0;
  const double w = m.state().omega_m;
  // Only friction loads the shaft: a small positive slip, well under 1 %.
  EXPECT_LT(w, w_sync);
  EXPECT_GT(w, 0.99 * w_sync);
  // Motoring: positive torque balancing friction.
  EXPECT_GT(m.torque(), 0.0);
  EXPECT_NEAR(m.torque(), m.parameters().Cf * w, 0.01);
  // No-load current about 1.03 A RMS (THESIS-NOTES): |i_s| is the phase peak.
  EXPECT_NEAR(m.stator_current().norm() / std::sqrt(2.0), 1.03, 0.02);
}

TEST(InductionMotor, TorqueSignFollowsSlip) {
  const double w_sync = kTwoPi * 50.0 / 2.0;
  for (double ratio : {0.9, 1.1}) {
    InductionMotor m{MotorParameters{}};
    InductionMotorState x;
    x.omega_m = ratio * w_sync;
    m.set_state(x);
    m.set_speed_held(true);
    run(m, 230.0, 50.0, 0.0, 0.6, 50e-6);
    EXPECT_DOUBLE_EQ(m.state().omega_m, ratio * w_sync) << "speed must be held";
    // Below synchronous speed it motors, above it generates.
    if (ratio < 1.0) {
      EXPECT_GT(m.torque(), 0.5);
    } else {
      EXPECT_LT(m.torque(), -0.5);
    }
    // Input power has the sign of the torque (generating returns energy), 3/2 v.i (amplitude-invariant).
    const double p_in = 1.5 * supply(230.0, 50.0, 0.6).dot(m.stator_current());
    EXPECT_EQ(p_in > 0.0, ratio < 1.0) << "p_in " << p_in;
  }
}

TEST(InductionMotor, OpenStatorCoastsWithDecayingRotorFlux) {
  InductionMotor m{MotorParameters{}};
  run(m, 230.0, 50.0, 0.0, 0.8, 25e-6);
  const double w0 = m.state().omega_m;
  const double psi0 = m.state().psi_r.norm();
  m.open_stator();
  EXPECT_LT(m.stator_current().norm(), 1e-12);
  for (int k = 0; k < 4000; ++k) m.integrate_open_stator(0.0, 25e-6);  // 0.1 s
  EXPECT_LT(m.stator_current().norm(), 1e-9);
  EXPECT_DOUBLE_EQ(m.torque(), 0.0);
  // Rotor flux decays with Lr/Rr = 66.7 ms: exp(-0.1 / 0.0667) = 0.223.
  const auto& p = m.parameters();
  EXPECT_NEAR(m.state().psi_r.norm() / psi0, std::exp(-0.1 * p.Rr / p.Lr), 1e-6);
  // Friction alone: omega(t) = omega0 exp(-Cf t / J).
  EXPECT_NEAR(m.state().omega_m / w0, std::exp(-0.1 * p.Cf / p.J), 1e-9);
}
