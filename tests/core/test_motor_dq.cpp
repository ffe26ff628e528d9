#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/induction_motor.hpp"
#include "drivebench/core/motor_dq_model.hpp"

using namespace drivebench::core;

// Thesis Fig 2.10: direct-on-line start at 230 V / 50 Hz, 4 N m load step at
// 2.5 s. The alpha-beta model and the independent synchronous-frame model
// must agree to 1e-6 (relative to the largest value of each signal) and the
// final speed must be the equivalent-circuit operating point.
TEST(MotorDqModel, AgreesWithAlphaBetaModelOnDolStartWithLoadStep) {
  const MotorParameters params;
  InductionMotor ab{params};
  MotorDqModel dq{params};
  const double f = 50.0, ws = kTwoPi * f, a = std::sqrt(2.0) * 230.0, h = 25e-6;
  auto v_ab = [&](double t) { return AlphaBeta{a * std::cos(ws * t), a * std::sin(ws * t)}; };
  const Dq v_dq(a, 0.0);  // the frame is aligned with the supply voltage
  const long n = std::lround(5.0 / h);
  double max_dw = 0.0, max_w = 0.0, max_dte = 0.0, max_te = 0.0, max_dpsi = 0.0, max_psi = 0.0;
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    const double load = t >= 2.5 ? 4.0 : 0.0;
    ab.integrate(v_ab(t), v_ab(t + 0.5 * h), v_ab(t + h), load, h);
    dq.integrate(v_dq, ws, load, h);
    max_dw = std::max(max_dw, std::fabs(ab.state().omega_m - dq.state().omega_m));
    max_w = std::max(max_w, std::fabs(ab.state().omega_m));
    max_dte = std::max(max_dte, std::fabs(ab.torque() - dq.torque()));
    max_te = std::max(max_te, std::fabs(ab.torque()));
    max_dpsi = std::max(max_dpsi, (ab.state().psi_s - dq.stator_flux_alpha_beta()).norm());
    max_psi = std::max(max_psi, ab.state().psi_s.norm());
  }
  EXPECT_LT(max_dw / max_w, 1e-6);
  EXPECT_LT(max_dte / max_te, 1e-6);
  EXPECT_LT(max_dpsi / max_psi, 1e-6);
  EXPECT_NEAR(ab.state().theta_m, dq.state().theta_m, 1e-6 * ab.state().theta_m);
  // The start has the classic torque overshoot of a DOL start (well above the load).
  EXPECT_GT(max_te, 8.0);

  EquivalentCircuit ec{params};
  const double w_ec = ec.speed_for_load(230.0, 50.0, 4.0);
  EXPECT_NEAR(rad_s_to_rpm(ab.state().omega_m), rad_s_to_rpm(w_ec), 0.5);
  EXPECT_NEAR(rad_s_to_rpm(dq.state().omega_m), rad_s_to_rpm(w_ec), 0.5);
  EXPECT_NEAR(ab.torque(), 4.0 + params.Cf * ab.state().omega_m, 0.01);
}

TEST(MotorDqModel, RejectsInvalidParameters) {
  MotorParameters p;
  p.J = 0.0;
  EXPECT_THROW(MotorDqModel{p}, std::invalid_argument);
}
