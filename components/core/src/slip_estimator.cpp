#include "drivebench/core/slip_estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace drivebench::core {

SlipEstimator::SlipEstimator(const MotorParameters& motor) : p_(motor.pole_pairs) {
  const auto errors = validate(motor);
  if (!errors.empty()) throw std::invalid_argument("SlipEstimator: " + errors.front());
  const double r = (motor.Ls / motor.M) * (motor.Ls / motor.M);
  rr_ = motor.Rr * r;
  n_ = motor.sigma() * motor.Lr * r;
}

double SlipEstimator::torque(double omega_sl, double psi_s) const {
  return 1.5 * p_ * psi_s * psi_s * rr_ * omega_sl / (rr_ * rr_ + omega_sl * omega_sl * n_ * n_);
}

SlipEstimate SlipEstimator::estimate(double te, double psi_s, double omega_s) const {
  SlipEstimate e;
  // In terms of w_sl: Te N'^2 w_sl^2 - K w_sl + Te R'r^2 = 0, K = 3/2 p R'r |psi_s|^2.
  const double kk = 1.5 * p_ * rr_ * psi_s * psi_s;
  double disc = kk * kk - 4.0 * te * te * n_ * n_ * rr_ * rr_;
  if (disc < 0.0) {
    disc = 0.0;  // clamp to the breakdown slip w_sl = R'r / N'
    e.beyond_breakdown = true;
  }
  const double den = kk + std::sqrt(disc);
  e.omega_sl = den > 0.0 ? 2.0 * te * rr_ * rr_ / den : 0.0;
  if (e.beyond_breakdown) e.omega_sl = std::copysign(rr_ / n_, te);
  e.slip = omega_s != 0.0 ? e.omega_sl / omega_s : 0.0;
  e.omega_m = (omega_s - e.omega_sl) / p_;
  return e;
}

}  // namespace drivebench::core
