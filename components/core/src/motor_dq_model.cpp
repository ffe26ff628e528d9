#include "drivebench/core/motor_dq_model.hpp"

#include <stdexcept>
#include <string>

namespace drivebench::core {

MotorDqModel::MotorDqModel(const MotorParameters& params) : p_(params) {
  const auto errors = validate(params);
  if (!errors.empty()) {
    std::string msg = "MotorDqModel: invalid motor parameters:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
  d_ = p_.Ls * p_.Lr - p_.M * p_.M;
}

Dq MotorDqModel::stator_current() const { return (p_.Lr * x_.psi_s - p_.M * x_.psi_r) / d_; }
Dq MotorDqModel::rotor_current() const { return (p_.Ls * x_.psi_r - p_.M * x_.psi_s) / d_; }
double MotorDqModel::torque() const { return 1.5 * p_.pole_pairs * cross(x_.psi_s, stator_current()); }

void MotorDqModel::integrate(const Dq& v, double wf, double t_load, double h) {
  // Written with Eigen vectors on purpose (a different code path from the
  // plain-double alpha-beta model it checks).
  struct D {
    Dq ps, pr;
    double w;
  };
  auto f = [&](const Dq& ps, const Dq& pr, double w) {
    const Dq is = (p_.Lr * ps - p_.M * pr) / d_;
    const Dq ir = (p_.Ls * pr - p_.M * ps) / d_;
    const double te = 1.5 * p_.pole_pairs * cross(ps, is);
    return D{v - p_.Rs * is - wf * rotate90(ps), -p_.Rr * ir - (wf - p_.pole_pairs * w) * rotate90(pr),
             (te - t_load - p_.Cf * w) / p_.J};
  };
  const Dq ps = x_.psi_s, pr = x_.psi_r;
  const double w = x_.omega_m;
  const D k1 = f(ps, pr, w);
  const D k2 = f(ps + 0.5 * h * k1.ps, pr + 0.5 * h * k1.pr, w + 0.5 * h * k1.w);
  const D k3 = f(ps + 0.5 * h * k2.ps, pr + 0.5 * h * k2.pr, w + 0.5 * h * k2.w);
  const D k4 = f(ps + h * k3.ps, pr + h * k3.pr, w + h * k3.w);
  x_.psi_s += h / 6.0 * (k1.ps + 2.0 * k2.ps + 2.0 * k3.ps + k4.ps);
  x_.psi_r += h / 6.0 * (k1.pr + 2.0 * k2.pr + 2.0 * k3.pr + k4.pr);
  // theta_m' = omega_m, integrated with the same RK4 weights.
  x_.theta_m += h / 6.0 * (w + 2.0 * (w + 0.5 * h * k1.w) + 2.0 * (w + 0.5 * h * k2.w) + (w + h * k3.w));
  x_.omega_m += h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
  x_.theta_frame += wf * h;
}

}  // namespace drivebench::core
