#include "drivebench/core/induction_motor.hpp"

#include <stdexcept>
#include <string>

namespace drivebench::core {

InductionMotor::InductionMotor(const MotorParameters& params) : p_(params) {
  const auto errors = validate(params);
  if (!errors.empty()) {
    std::string msg = "InductionMotor: invalid motor parameters:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
  const double d = p_.Ls * p_.Lr - p_.M * p_.M;
  c_.a_ss = p_.Lr / d;
  c_.a_sr = p_.M / d;
  c_.a_rs = p_.M / d;
  c_.a_rr = p_.Ls / d;
  c_.Rs = p_.Rs;
  c_.Rr = p_.Rr;
  c_.p = p_.pole_pairs;
  c_.kt = 1.5 * p_.pole_pairs;
  c_.inv_J = 1.0 / p_.J;
  c_.Cf = p_.Cf;
  c_.m_over_lr = p_.M / p_.Lr;
}

void InductionMotor::reset() { x_ = InductionMotorState{}; }

void InductionMotor::integrate(const AlphaBeta& v0, const AlphaBeta& vm, const AlphaBeta& v1, double t_load,
                               double h) {
  const Coefficients c = c_;
  const double hold = speed_held_ ? 0.0 : 1.0;
  auto f = [&c, hold, t_load](const double* x, double va, double vb, double* dx) {
    const double isa = c.a_ss * x[0] - c.a_sr * x[2];
    const double isb = c.a_ss * x[1] - c.a_sr * x[3];
    const double ira = c.a_rr * x[2] - c.a_rs * x[0];
    const double irb = c.a_rr * x[3] - c.a_rs * x[1];
    const double wr = c.p * x[4];
    dx[0] = va - c.Rs * isa;
    dx[1] = vb - c.Rs * isb;
    dx[2] = -c.Rr * ira - wr * x[3];
    dx[3] = -c.Rr * irb + wr * x[2];
    const double te = c.kt * (x[0] * isb - x[1] * isa);
    dx[4] = hold * (te - t_load - c.Cf * x[4]) * c.inv_J;
    dx[5] = x[4];
  };
  // Plain doubles for the stages (no Eigen temporaries in the inner loop):
  // psi_s alpha, beta, psi_r alpha, beta, omega_m, theta_m.
  double x0[6] = {x_.psi_s[0], x_.psi_s[1], x_.psi_r[0], x_.psi_r[1], x_.omega_m, x_.theta_m};
  double k1[6], k2[6], k3[6], k4[6], xt[6];
  f(x0, v0[0], v0[1], k1);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + 0.5 * h * k1[i];
  f(xt, vm[0], vm[1], k2);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + 0.5 * h * k2[i];
  f(xt, vm[0], vm[1], k3);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + h * k3[i];
  f(xt, v1[0], v1[1], k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < 6; ++i) x0[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  x_.psi_s = {x0[0], x0[1]};
  x_.psi_r = {x0[2], x0[3]};
  x_.omega_m = x0[4];
  x_.theta_m = x0[5];
}

InductionMotor::SubstepFlow InductionMotor::integrate_partly_open(const AlphaBeta& v_fixed, const AlphaBeta& n,
                                                                  double t_load, double h) {
  const Coefficients c = c_;
  const double hold = speed_held_ ? 0.0 : 1.0;
  const double na = n[0], nb = n[1];
  // Same right-hand side as integrate(), with the open-phase voltage computed
  // from the state; also returns the applied voltage and power of the stage.
  auto f = [&c, hold, t_load, na, nb, &v_fixed](const double* x, double* dx, double* v, double& p) {
    const double isa = c.a_ss * x[0] - c.a_sr * x[2];
    const double isb = c.a_ss * x[1] - c.a_sr * x[3];
    const double ira = c.a_rr * x[2] - c.a_rs * x[0];
    const double irb = c.a_rr * x[3] - c.a_rs * x[1];
    const double wr = c.p * x[4];
    dx[2] = -c.Rr * ira - wr * x[3];
    dx[3] = -c.Rr * irb + wr * x[2];
    const double e = na * (c.Rs * isa + c.m_over_lr * dx[2]) + nb * (c.Rs * isb + c.m_over_lr * dx[3]);
    v[0] = v_fixed[0] + na * e;
    v[1] = v_fixed[1] + nb * e;
    dx[0] = v[0] - c.Rs * isa;
    dx[1] = v[1] - c.Rs * isb;
    const double te = c.kt * (x[0] * isb - x[1] * isa);
    dx[4] = hold * (te - t_load - c.Cf * x[4]) * c.inv_J;
    dx[5] = x[4];
    p = 1.5 * (v[0] * isa + v[1] * isb);
  };
  double x0[6] = {x_.psi_s[0], x_.psi_s[1], x_.psi_r[0], x_.psi_r[1], x_.omega_m, x_.theta_m};
  double k1[6], k2[6], k3[6], k4[6], xt[6];
  double v1[2], v2[2], v3[2], v4[2], p1, p2, p3, p4;
  f(x0, k1, v1, p1);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + 0.5 * h * k1[i];
  f(xt, k2, v2, p2);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + 0.5 * h * k2[i];
  f(xt, k3, v3, p3);
  for (int i = 0; i < 6; ++i) xt[i] = x0[i] + h * k3[i];
  f(xt, k4, v4, p4);
  const double h6 = h / 6.0;
  for (int i = 0; i < 6; ++i) x0[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  x_.psi_s = {x0[0], x0[1]};
  x_.psi_r = {x0[2], x0[3]};
  x_.omega_m = x0[4];
  x_.theta_m = x0[5];
  SubstepFlow flow;
  flow.v_mean = {(v1[0] + 2.0 * v2[0] + 2.0 * v3[0] + v4[0]) / 6.0, (v1[1] + 2.0 * v2[1] + 2.0 * v3[1] + v4[1]) / 6.0};
  flow.p_in = (p1 + 2.0 * p2 + 2.0 * p3 + p4) / 6.0;
  return flow;
}

void InductionMotor::zero_current_along(const AlphaBeta& n) {
  // i_s = a_ss psi_s - a_sr psi_r: moving psi_s by -n (n.i_s) / a_ss cancels n.i_s.
  x_.psi_s -= n * (n.dot(stator_current()) / c_.a_ss);
}

void InductionMotor::open_stator() { x_.psi_s = c_.m_over_lr * x_.psi_r; }

void InductionMotor::integrate_open_stator(double t_load, double h) {
  const Coefficients c = c_;
  const double hold = speed_held_ ? 0.0 : 1.0;
  const double rr_over_lr = c.Rr * c.a_rr - c.Rr * c.a_rs * c.m_over_lr;  // = Rr / Lr when i_s = 0
  auto f = [&c, hold, t_load, rr_over_lr](const double* x, double* dx) {
    const double wr = c.p * x[2];
    dx[0] = -rr_over_lr * x[0] - wr * x[1];
    dx[1] = -rr_over_lr * x[1] + wr * x[0];
    dx[2] = hold * (-t_load - c.Cf * x[2]) * c.inv_J;
    dx[3] = x[2];
  };
  double x0[4] = {x_.psi_r[0], x_.psi_r[1], x_.omega_m, x_.theta_m};
  double k1[4], k2[4], k3[4], k4[4], xt[4];
  f(x0, k1);
  for (int i = 0; i < 4; ++i) xt[i] = x0[i] + 0.5 * h * k1[i];
  f(xt, k2);
  for (int i = 0; i < 4; ++i) xt[i] = x0[i] + 0.5 * h * k2[i];
  f(xt, k3);
  for (int i = 0; i < 4; ++i) xt[i] = x0[i] + h * k3[i];
  f(xt, k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < 4; ++i) x0[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  x_.psi_r = {x0[0], x0[1]};
  x_.psi_s = c.m_over_lr * x_.psi_r;
  x_.omega_m = x0[2];
  x_.theta_m = x0[3];
}

AlphaBeta InductionMotor::stator_current() const { return c_.a_ss * x_.psi_s - c_.a_sr * x_.psi_r; }
AlphaBeta InductionMotor::rotor_current() const { return c_.a_rr * x_.psi_r - c_.a_rs * x_.psi_s; }
double InductionMotor::torque() const { return c_.kt * cross(x_.psi_s, stator_current()); }

double InductionMotor::magnetic_energy() const {
  return 0.75 * (x_.psi_s.dot(stator_current()) + x_.psi_r.dot(rotor_current()));
}

double InductionMotor::copper_losses() const {
  return 1.5 * (c_.Rs * stator_current().squaredNorm() + c_.Rr * rotor_current().squaredNorm());
}

}  // namespace drivebench::core
