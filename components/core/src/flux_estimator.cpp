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
  if (!(std::isfinite(config.omega_f_ratio) && config.omega_f_ratio >= 0.0))
    throw std::invalid_argument("StatorFluxEstimator: omega_f_ratio must be finite and >= 0");
}

StatorFluxEstimator::StatorFluxEstimator(const MotorParameters& motor, double k, double omega_f)
    : StatorFluxEstimator(from_motor(motor, k, omega_f)) {}

void StatorFluxEstimator::reset() {
  alpha_axis_.reset();
  beta_axis_.reset();
  alpha_axis_.set_omega_f(config_.omega_f);
  beta_axis_.set_omega_f(config_.omega_f);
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
  alpha_axis_.scale_omega_f(config_.omega_f, config_.omega_f_ratio, w);
  beta_axis_.scale_omega_f(config_.omega_f, config_.omega_f_ratio, w);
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

void StatorFluxObserver::reset() {
  psi_.setZero();
  mean_.setZero();
  mean_integral_.setZero();
  i_prev_.setZero();
  first_ = true;
  omega_ = rotation_ = 0.0;
  a_eff_ = 0.0;
  notch_alpha_.reset();
  notch_beta_.reset();
}

AlphaBeta StatorFluxObserver::voltage_offset() const { return a_eff_ * a_eff_ / 3.0 * mean_integral_; }

const AlphaBeta& StatorFluxObserver::step(const AlphaBeta& v, const AlphaBeta& i, double dt) {
  if (first_) {
    i_prev_ = i;
    first_ = false;
  }
  const AlphaBeta prev = psi_;
  AlphaBeta correction = AlphaBeta::Zero();
  // The drift loop is gated and scaled on the flux rotation low-passed at
  // 50 rad/s, not on omega_: under DTC at low speed the flux moves in jerks
  // (active vectors turn it at ~2 Vdc / (3 |psi|), ~390 rad/s; zero vectors
  // stop it), so omega_ swung across min_rotation and 10 a within each
  // switching pattern, the loop ran intermittently in a sector-dependent
  // way, and the estimate rippled at the stator frequency: 174 rpm with the
  // encoder and ideal sensors swung +-15 % (dtc-nedc-encoder's 15 km/h
  // holds), against 1 % with a pure integrator and 2.5 % (decaying to 1 %
  // in 1.5 s) with this filter.
  rotation_ += std::min(1.0, 50.0 * dt) * (omega_ - rotation_);
  const bool turning = std::abs(rotation_) > min_rotation_;
  if (a_ > 0.0 && turning) {
    a_eff_ = std::min(a_, ratio_ * std::abs(rotation_));
    correction = a_eff_ * mean_ + a_eff_ * a_eff_ / 3.0 * mean_integral_;
  }
  psi_ += dt * (v - 0.5 * rs_ * (i + i_prev_) - correction);
  i_prev_ = i;
  AlphaBeta x = psi_;
  if (notch_) {  // runs every sample, so that it is settled when the loop starts
    const auto c = notch_alpha_.coefficients(std::max(std::abs(rotation_), std::max(min_rotation_, 1.0)), dt);
    x -= AlphaBeta(notch_alpha_.step(psi_[0], c)[0], notch_beta_.step(psi_[1], c)[0]);
  }
  if (a_eff_ > 0.0 && turning) {
    mean_ += std::min(1.0, 3.0 * a_eff_ * dt) * (x - mean_);
    mean_integral_ += dt * mean_;
  }
  // Rotation speed of the flux vector, low-passed at 200 rad/s (gating,
  // field weakening and display only).
  if (prev.squaredNorm() > 1e-6 && psi_.squaredNorm() > 1e-6) {
    const double dtheta = std::atan2(cross(prev, psi_), prev.dot(psi_));
    omega_ += std::min(1.0, 200.0 * dt) * (dtheta / dt - omega_);
  }
  return psi_;
}

RotorFluxSpeed::RotorFluxSpeed(const MotorParameters& motor, const RotorFluxSpeedConfig& config)
    : rs_(motor.Rs), rr_(motor.Rr), lr_m_(motor.Lr / motor.M), sigma_ls_(motor.sigma() * motor.Ls),
      p_(motor.pole_pairs), config_(config) {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonneg(config.tau) || !nonneg(config.prefilter_tau) || !nonneg(config.flux_dc_rejection))
    throw std::invalid_argument("RotorFluxSpeed: tau, prefilter_tau and flux_dc_rejection must be finite and >= 0");
  if (!(std::isfinite(config.omega_c) && config.omega_c > 0.0))
    throw std::invalid_argument("RotorFluxSpeed: omega_c must be finite and > 0");
  if (config.flux_dc_rejection > 0.0) {
    DcRejectionConfig d;
    d.omega_f_max = config.flux_dc_rejection;
    dc_ = DcRejection(d);
  }
}

void RotorFluxSpeed::reset() {
  psi_s_.setZero();
  hp_.setZero();
  psi_r_.setZero();
  i_prev_.setZero();
  dc_.reset();
  first_ = true;
  valid_ = false;
  omega_m_ = omega_psi_ = pre_ = 0.0;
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
  const double wc = std::clamp(0.1 * w_abs, 0.5, config_.omega_c);
  hp_ = (hp_ + dt * (v_s - 0.5 * rs_ * (i_s + i_prev_))) / (1.0 + wc * dt);
  i_prev_ = i_s;
  const double ratio = std::copysign(wc / std::max(w_abs, 10.0 * wc), omega_psi_);
  psi_s_ = hp_ + ratio * AlphaBeta(hp_[1], -hp_[0]);
  const AlphaBeta prev = psi_r_;
  psi_r_ = lr_m_ * (psi_s_ - sigma_ls_ * i_s);
  // The DC estimate learns only while the flux turns (DcRejection holds it
  // below 2 Hz): a magnetising flux at rest is DC on purpose.
  if (config_.flux_dc_rejection > 0.0) psi_r_ = dc_.step({psi_r_, omega_psi_, valid_}, dt).ac;
  const double r2 = psi_r_.squaredNorm();
  // 0.1 Wb: far below the ~0.9 Wb working flux, far above the integrator noise.
  valid_ = r2 > 0.01 && prev.squaredNorm() > 0.01;
  if (!valid_) return omega_m_;
  const double w_psi = std::atan2(cross(prev, psi_r_), prev.dot(psi_r_)) / dt;
  const double te = 1.5 * p_ * cross(psi_s_, i_s);
  const double w_sl = rr_ * te / (1.5 * p_ * r2);
  auto gain = [dt](double tau) { return tau > 0.0 ? 1.0 - std::exp(-dt / tau) : 1.0; };
  const double a = gain(config_.tau);
  double speed = (w_psi - w_sl) / p_;
  if (config_.prefilter_tau > 0.0) {
    pre_ += gain(config_.prefilter_tau) * (speed - pre_);
    speed = pre_;
  }
  omega_psi_ += a * (w_psi - omega_psi_);
  omega_m_ += a * (speed - omega_m_);
  return omega_m_;
}

}  // namespace drivebench::core
