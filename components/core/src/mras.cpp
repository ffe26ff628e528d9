#include "drivebench/core/mras.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

namespace drivebench::core {

Mras::Mras(const MotorParameters& motor, const MrasConfig& config) : motor_(motor), config_(config) {
  const auto errors = validate(motor);
  if (!errors.empty()) throw std::invalid_argument("Mras: " + errors.front());
  if (!(config.kp >= 0.0) || !(config.ki >= 0.0) || !(config.omega_max > 0.0) || !(config.min_flux >= 0.0))
    throw std::invalid_argument("MrasConfig: kp, ki, min_flux must be >= 0 and omega_max > 0");
  reset();
}

void Mras::reset() {
  psi_adj_.setZero();
  i_prev_.setZero();
  integral_ = 0.0;
  omega_r_ = 0.0;
}

MrasOutput Mras::step(const AlphaBeta& psi_s, const AlphaBeta& i_s, double dt) {
  MrasOutput o;
  const double lr = motor_.Lr, m = motor_.M;
  o.psi_r_reference = (lr / m) * (psi_s - motor_.sigma() * motor_.Ls * i_s);

  // Adjustable model with the speed of the previous step.
  const double tr = lr / motor_.Rr;
  const std::complex<double> lambda(-1.0 / tr, omega_r_);
  const std::complex<double> phi = std::exp(lambda * dt);
  const std::complex<double> gain = (phi - 1.0) / lambda * (m / tr);
  // Input averaged over the step (i_s[n-1] + i_s[n]) / 2: a held i_s[n]
  // would shift the adjustable flux by half a sample (w T / 2 rad), which
  // shows up as a slip-proportional speed bias.
  const AlphaBeta i_mid = 0.5 * (i_s + i_prev_);
  i_prev_ = i_s;
  const std::complex<double> psi = phi * std::complex<double>(psi_adj_[0], psi_adj_[1]) +
                                   gain * std::complex<double>(i_mid[0], i_mid[1]);
  psi_adj_ = {psi.real(), psi.imag()};
  o.psi_r_adjustable = psi_adj_;

  const double ref2 = o.psi_r_reference.squaredNorm();
  if (ref2 > config_.min_flux * config_.min_flux) {
    o.error = cross(psi_adj_, o.psi_r_reference) / ref2;
    integral_ = std::clamp(integral_ + config_.ki * o.error * dt, -config_.omega_max, config_.omega_max);
    omega_r_ = std::clamp(integral_ + config_.kp * o.error, -config_.omega_max, config_.omega_max);
  }
  o.omega_r = omega_r_;
  o.omega_m = omega_r_ / motor_.pole_pairs;
  return o;
}

}  // namespace drivebench::core
