#include "drivebench/core/flux_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

namespace {
StatorFluxEstimatorConfig from_motor(const MotorParameters& m, double k, double omega_f) {
  StatorFluxEstimatorConfig c;
  c.Rs = m.Rs;
  c.pole_pairs = m.pole_pairs;
  c.k = k;
  c.omega_f = omega_f;
  return c;
}
}  // namespace

StatorFluxEstimator::StatorFluxEstimator(const StatorFluxEstimatorConfig& config)
    : config_(config), alpha_axis_(config.k, config.omega_f), beta_axis_(config.k, config.omega_f) {
  if (!(config.Rs >= 0.0) || !std::isfinite(config.Rs)) throw std::invalid_argument("StatorFluxEstimator: Rs >= 0");
  if (config.pole_pairs < 1) throw std::invalid_argument("StatorFluxEstimator: pole_pairs >= 1");
  if (!(config.k > 0.0) || !(config.omega_f > 0.0) || !(config.omega_min > 0.0))
    throw std::invalid_argument("StatorFluxEstimator: k, omega_f and omega_min must be > 0");
}

StatorFluxEstimator::StatorFluxEstimator(const MotorParameters& motor, double k, double omega_f)
    : StatorFluxEstimator(from_motor(motor, k, omega_f)) {}

void StatorFluxEstimator::reset() {
  alpha_axis_.reset();
  beta_axis_.reset();
  i_prev_.setZero();
  first_ = true;
}

StatorFluxOutput StatorFluxEstimator::step(const AlphaBeta& v_s, const AlphaBeta& i_s, double omega, double dt) {
  const double w = std::max(std::abs(omega), config_.omega_min);
  StatorFluxOutput o;
  const bool mean = config_.voltage_period_mean;
  if (first_) {
    i_prev_ = i_s;
    first_ = false;
  }
  // The current at the voltage's instant (see the header: period-mean voltage).
  o.emf = v_s - config_.Rs * (mean ? 0.5 * (i_s + i_prev_) : i_s);
  i_prev_ = i_s;
  const auto c = alpha_axis_.sogi().coefficients(w, dt);  // both axes share one tan()
  const EsogiOutput ea = alpha_axis_.step(o.emf[0], c, dt);
  const EsogiOutput eb = beta_axis_.step(o.emf[1], c, dt);
  if (mean) {
    // Advance from t_k - dt/2 to t_k: psi_x = E/w sin(th + d) = (beta_x cos d + alpha_x sin d) / w.
    const double d = 0.5 * w * dt;
    // d is ~0.016 at 50 Hz and 10 kHz: the series (error < 2e-9 below 0.1)
    // keeps two trig calls off the per-sample path.
    const double d2 = d * d;
    const double cd = d < 0.1 ? 1.0 - 0.5 * d2 * (1.0 - d2 / 12.0) : std::cos(d);
    const double sd = d < 0.1 ? d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)) : std::sin(d);
    o.psi_s = AlphaBeta(ea.beta * cd + ea.alpha * sd, eb.beta * cd + eb.alpha * sd) / w;
  } else {
    o.psi_s = AlphaBeta(ea.beta, eb.beta) / w;
  }
  o.magnitude = o.psi_s.norm();
  o.te = 1.5 * config_.pole_pairs * cross(o.psi_s, i_s);
  return o;
}

}  // namespace drivebench::core

namespace drivebench::core {

void RotorFluxSpeed::reset() {
  psi_s_.setZero();
  hp_.setZero();
  psi_r_.setZero();
  i_prev_.setZero();
  first_ = true;
  valid_ = false;
  omega_m_ = omega_psi_ = 0.0;
}

double RotorFluxSpeed::step(const AlphaBeta& v_s, const AlphaBeta& i_s, double dt) {
  if (first_) {
    i_prev_ = i_s;
    first_ = false;
  }
  // High-pass corner scaled with the flux rotation (fast decay of the
  // magnetisation DC once the flux turns, no drift at rest), and its gain
  // and phase at the rotation speed w undone: H(jw) = jw / (jw + wc), so
  // psi = psi_hp (1 + wc / (j w)) = psi_hp - j (wc / w) psi_hp.
  const double w_abs = std::abs(omega_psi_);
  const double wc = std::clamp(0.1 * w_abs, 0.5, omega_c_);
  hp_ = (hp_ + dt * (v_s - 0.5 * rs_ * (i_s + i_prev_))) / (1.0 + wc * dt);
  i_prev_ = i_s;
  const double ratio = std::copysign(wc / std::max(w_abs, 10.0 * wc), omega_psi_);
  psi_s_ = hp_ + ratio * AlphaBeta(hp_[1], -hp_[0]);
  const AlphaBeta prev = psi_r_;
  psi_r_ = lr_m_ * (psi_s_ - sigma_ls_ * i_s);
  const double r2 = psi_r_.squaredNorm();
  // 0.1 Wb: far below the ~0.9 Wb working flux, far above the integrator noise.
  valid_ = r2 > 0.01 && prev.squaredNorm() > 0.01;
  if (!valid_) return omega_m_;
  const double w_psi = std::atan2(cross(prev, psi_r_), prev.dot(psi_r_)) / dt;
  const double te = 1.5 * p_ * cross(psi_s_, i_s);
  const double w_sl = rr_ * te / (1.5 * p_ * r2);
  const double a = tau_ > 0.0 ? 1.0 - std::exp(-dt / tau_) : 1.0;
  omega_psi_ += a * (w_psi - omega_psi_);
  omega_m_ += a * ((w_psi - w_sl) / p_ - omega_m_);
  return omega_m_;
}

}  // namespace drivebench::core
