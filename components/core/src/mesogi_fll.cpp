#include "drivebench/core/mesogi_fll.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drivebench::core {

std::vector<std::string> validate(const MesogiFllConfig& c) {
  SogiFllConfig s;
  s.k = c.k;
  s.gamma = c.gamma;
  s.f_min = c.f_min;
  s.f_max = c.f_max;
  s.f_init = c.f_init;
  s.min_amplitude = c.min_amplitude;
  auto errors = validate(s);
  if (!(std::isfinite(c.omega_f) && c.omega_f > 0.0)) errors.push_back("omega_f must be finite and > 0 rad/s");
  if (!(std::isfinite(c.omega_f_ratio) && c.omega_f_ratio >= 0.0)) errors.push_back("omega_f_ratio must be finite and >= 0");
  for (std::size_t i = 0; i < c.harmonics.size(); ++i) {
    if (c.harmonics[i] < 2 || c.harmonics[i] > 100)
      errors.push_back("harmonic orders must lie in [2, 100] (got " + std::to_string(c.harmonics[i]) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (c.harmonics[i] == c.harmonics[j])
        errors.push_back("harmonic order " + std::to_string(c.harmonics[i]) + " listed twice");
  }
  return errors;
}

MesogiFll::MesogiFll(const MesogiFllConfig& config)
    : config_(config), fundamental_(config.k, config.omega_f) {
  const auto errors = validate(config);
  if (!errors.empty()) throw std::invalid_argument("MesogiFllConfig: " + errors.front());
  harmonics_.assign(config.harmonics.size(), Sogi(config.k));
  coeffs_.resize(config.harmonics.size());
  free_.resize(config.harmonics.size());
  active_.assign(config.harmonics.size(), 1);
  floor_ = fll_normalisation_floor(config.min_amplitude);
  reset();
}

void MesogiFll::reset() {
  fundamental_.reset();
  fundamental_.set_omega_f(config_.omega_f);
  gate_.reset();
  for (auto& h : harmonics_) h.reset();
  omega_ = kTwoPi * config_.f_init;
  pending_dt_ = 0.0;
  rejected_ = 0;
  last_ = {};
  last_.omega = omega_;
  last_.frequency = config_.f_init;
  last_.gated = true;
}

void MesogiFll::set_omega(double omega) {
  if (!std::isfinite(omega)) return;
  omega_ = std::clamp(std::abs(omega), kTwoPi * config_.f_min, kTwoPi * config_.f_max);
  last_.omega = omega_;
  last_.frequency = omega_ / kTwoPi;
}

MesogiFllOutput MesogiFll::step(double v, double dt) {
  if (!std::isfinite(v) || !std::isfinite(dt) || !(dt > 0.0)) {
    ++rejected_;
    if (std::isfinite(dt) && dt > 0.0) pending_dt_ += dt;  // integrate over the gap on the next good sample
    MesogiFllOutput out = last_;
    out.rejected = true;
    return out;
  }
  dt += pending_dt_;
  pending_dt_ = 0.0;

  // Solve the decoupling loop. For unit i: alpha_i = P_i + g_i u_i and
  // u_i = v - (S - alpha_i) with S the sum of all alphas, hence
  //   alpha_i = (P_i + g_i (v - S)) / (1 - g_i)   and
  //   S = sum((P_i + g_i v)/(1 - g_i)) / (1 + sum(g_i/(1 - g_i))).
  // g_i = k c/(1 + k c + c^2) < 1 always, so the loop is well posed.
  const Sogi::Coefficients c1 = fundamental_.sogi().coefficients(omega_, dt);
  const double p1 = fundamental_.sogi().free_alpha(c1);
  double num = (p1 + c1.n1 * v) / (1.0 - c1.n1);
  double den = 1.0 + c1.n1 / (1.0 - c1.n1);
  for (std::size_t j = 0; j < harmonics_.size(); ++j) {
    const double wh = config_.harmonics[j] * omega_;
    // A harmonic at or near Nyquist cannot be tracked (it aliases): such a
    // unit is switched off and cleared until the frequency comes back down.
    active_[j] = wh * dt < 0.9 * kPi;
    if (!active_[j]) {
      harmonics_[j].reset();
      continue;
    }
    coeffs_[j] = harmonics_[j].coefficients(wh, dt);
    free_[j] = harmonics_[j].free_alpha(coeffs_[j]);
    const double g = coeffs_[j].n1;
    num += (free_[j] + g * v) / (1.0 - g);
    den += g / (1.0 - g);
  }
  const double sum = num / den;
  for (std::size_t j = 0; j < harmonics_.size(); ++j) {
    if (!active_[j]) continue;
    const double g = coeffs_[j].n1;
    const double a = (free_[j] + g * (v - sum)) / (1.0 - g);
    harmonics_[j].step(v - sum + a, coeffs_[j]);
  }
  const double a1 = (p1 + c1.n1 * (v - sum)) / (1.0 - c1.n1);
  const double u1 = v - sum + a1;
  fundamental_.scale_omega_f(config_.omega_f, config_.omega_f_ratio, omega_);
  const EsogiOutput f = fundamental_.step(u1, c1, dt);

  const double e = u1 - f.alpha - f.dc;
  const double amp2 = f.alpha * f.alpha + f.beta * f.beta;
  const double amp = std::sqrt(amp2);
  // Gate on the input's AC content: the DC-free fundamental output plus what
  // the fundamental unit does not pass. A DC-only input (DC magnetisation)
  // closes it (the ESOGI output is DC-free), and an FLL far off the input
  // frequency, whose output is tiny, keeps adapting instead of being frozen
  // there (dtc-sensorless-steps re-acquires after losing 200 rpm only so).
  const double ac = std::sqrt(amp2 + gate_.step(e, fundamental_.omega_f(), dt));
  const bool gated = ac < config_.min_amplitude;
  if (!gated) {
    const double g = config_.k * omega_ * config_.gamma / std::max(amp2, floor_);
    omega_ = std::clamp(omega_ - dt * g * e * f.beta, kTwoPi * config_.f_min, kTwoPi * config_.f_max);
  }
  last_.alpha = f.alpha;
  last_.beta = f.beta;
  last_.dc = f.dc;
  last_.omega = omega_;
  last_.frequency = omega_ / kTwoPi;
  last_.amplitude = amp;
  last_.theta = std::atan2(f.beta, f.alpha);
  last_.error = e;
  last_.ac_amplitude = ac;
  last_.gated = gated;
  last_.rejected = false;
  return last_;
}

}  // namespace drivebench::core
