#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "drivebench/core/induction_motor.hpp"

using namespace drivebench::core;

// Energy balance of the alpha-beta model over a DOL start and a load step:
//   integral(p_in) = integral(copper + friction + T_load Omega) + dW_mag + dW_kin
// with p_in = 3/2 v_s . i_s (amplitude-invariant). Powers are integrated with
// the trapezoidal rule on the sub-step samples; the residual must stay below
// 0.1 % of the input energy.
TEST(InductionMotorEnergy, BalanceOverStartAndLoadStep) {
  const MotorParameters params;
  InductionMotor m{params};
  const double f = 50.0, ws = kTwoPi * f, a = std::sqrt(2.0) * 230.0, h = 25e-6;
  auto v = [&](double t) { return AlphaBeta{a * std::cos(ws * t), a * std::sin(ws * t)}; };
  auto load = [](double t) { return t >= 0.6 ? 3.0 : 0.0; };
  auto powers = [&](double t, double& p_in, double& p_out) {
    const double w = m.state().omega_m;
    p_in = 1.5 * v(t).dot(m.stator_current());
    p_out = m.copper_losses() + params.Cf * w * w + load(t) * w;
  };
  const double w0 = m.magnetic_energy() + m.kinetic_energy();
  double e_in = 0.0, e_out = 0.0, pi0, po0;
  powers(0.0, pi0, po0);
  const long n = std::lround(1.0 / h);
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    // The load switches exactly on a sub-step boundary, so it is constant within each sub-step.
    const double tl = load(t);
    m.integrate(v(t), v(t + 0.5 * h), v(t + h), tl, h);
    double pi1, po1;
    powers(t + h, pi1, po1);
    const double w = m.state().omega_m;
    po1 += (tl - load(t + h)) * w;  // end-point value with the load of this sub-step
    e_in += 0.5 * h * (pi0 + pi1);
    e_out += 0.5 * h * (po0 + po1);
    powers(t + h, pi0, po0);
  }
  const double stored = m.magnetic_energy() + m.kinetic_energy() - w0;
  ASSERT_GT(e_in, 100.0);
  EXPECT_GT(stored, 20.0);  // 1/2 J Omega^2 at about 150 rad/s is ~26 J
  const double residual = e_in - e_out - stored;
  EXPECT_LT(std::fabs(residual), 1e-3 * e_in) << "E_in " << e_in << " J, out " << e_out << " J, stored " << stored;
  std::printf("energy: in %.4f J, losses+output %.4f J, stored %.4f J, residual %.2e\n", e_in, e_out, stored,
              residual / e_in);
}
