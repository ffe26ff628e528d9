#include "drivebench/core/sogi.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drivebench::core {

Sogi::Coefficients Sogi::coefficients(double w, double dt) const {
  // Pre-warped Tustin: with c = tan(w dt / 2) the matrix A dt/2 of the state
  // equations becomes c [[-k, -1], [1, 0]]; x[n] = (I - A dt/2)^-1 ((I + A dt/2) x[n-1] + B dt/2 (v[n] + v[n-1])).
  // w dt/2 is capped at 0.49 pi so tan() stays finite (the SOGI is meaningless
  // that close to Nyquist anyway).
  const double half = std::clamp(0.5 * w * dt, 0.0, 0.49 * kPi);
  const double c = std::tan(half);
  const double kc = k_ * c;
  const double inv = 1.0 / (1.0 + kc + c * c);
  return {(1.0 - kc - c * c) * inv, -2.0 * c * inv, 2.0 * c * inv, (1.0 + kc - c * c) * inv, kc * inv, kc * c * inv};
}

std::vector<std::string> validate(const SogiFllConfig& c) {
  std::vector<std::string> errors;
  auto check = [&](bool ok, const char* what, double v) {
    if (!ok) {
      std::ostringstream os;
      os << what << " (got " << v << ")";
      errors.push_back(os.str());
    }
  };
  check(std::isfinite(c.k) && c.k > 0.0, "k must be finite and > 0", c.k);
  check(std::isfinite(c.gamma) && c.gamma >= 0.0, "gamma must be finite and >= 0", c.gamma);
  check(std::isfinite(c.f_min) && c.f_min > 0.0, "f_min must be finite and > 0 Hz", c.f_min);
  check(std::isfinite(c.f_max) && c.f_max > c.f_min, "f_max must be finite and > f_min", c.f_max);
  check(std::isfinite(c.f_init) && c.f_init >= c.f_min && c.f_init <= c.f_max, "f_init must lie in [f_min, f_max]",
        c.f_init);
  check(std::isfinite(c.min_amplitude) && c.min_amplitude >= 0.0, "min_amplitude must be finite and >= 0",
        c.min_amplitude);
  check(std::isfinite(c.gate_cutoff) && c.gate_cutoff > 0.0, "gate_cutoff must be finite and > 0 rad/s",
        c.gate_cutoff);
  return errors;
}

SogiFll::SogiFll(const SogiFllConfig& config) : config_(config), sogi_(config.k) {
  const auto errors = validate(config);
  if (!errors.empty()) throw std::invalid_argument("SogiFllConfig: " + errors.front());
  floor_ = 1e-12;  // absolute guard only; the working floor is relative to the input (step())
  reset();
}

void SogiFll::reset() {
  sogi_.reset();
  gate_.reset();
  omega_ = kTwoPi * config_.f_init;
  rejected_ = 0;
  pending_dt_ = 0.0;
  dc_sign_ = 0;
  input_time_ = 0.0;
  since_dc_flip_ = 1e300;  // no AC seen yet: a DC input holds at once
  last_ = {};
  last_.omega = omega_;
  last_.frequency = config_.f_init;
  last_.gated = true;
}

SogiFllOutput SogiFll::step(double v, double dt) {
  if (!std::isfinite(v) || !std::isfinite(dt) || !(dt > 0.0)) {
    // Skip the sample: the filter state keeps its last good value, and the
    // skipped time is added to the next good step so the SOGI integrates over
    // the gap (trapezoid between the two good samples) instead of seeing a
    // phase jump.
    ++rejected_;
    if (std::isfinite(dt) && dt > 0.0) pending_dt_ += dt;
    SogiFllOutput out = last_;
    out.rejected = true;
    return out;
  }
  dt += pending_dt_;
  pending_dt_ = 0.0;
  const AlphaBeta ab = sogi_.step(v, sogi_.coefficients(omega_, dt));
  const double e = v - ab[0];
  const double amp2 = ab[0] * ab[0] + ab[1] * ab[1];
  const double amp = std::sqrt(amp2);
  const double out_of_band = gate_.step(e, std::min(config_.gate_cutoff, 0.25 * omega_), config_.gate_cutoff, dt);
  // An FLL that swept down to its lower clamp (a reversal: the input passed
  // through 0 Hz) keeps in its SOGI the energy caught on the way down. At
  // f_min that ringing decays at k w_min / 2 = 0.6 1/s (k 0.4), and while it
  // dominates alpha and beta, e * beta no longer correlates with the input:
  // vf-reverse's FLL sat at 0.5-2 Hz for 1.7 s with a 33 Hz input. So while
  // on the clamp with the input mostly out of band, the output decays at
  // Gamma as well.
  if (omega_ <= kTwoPi * config_.f_min * (1.0 + 1e-9) && out_of_band > 3.0 * amp2) {
    sogi_.scale_state(std::exp(-config_.gamma * dt));
  }
  const double beta_ac = ab[1] - sogi_.k() * gate_.dc();  // beta without the DC that a DC input leaves in it
  const double ac = std::sqrt(ab[0] * ab[0] + beta_ac * beta_ac + out_of_band);
  // Freeze while the input carries too little signal: its AC content plus
  // its DC. The input's, not the SOGI output's: a SOGI far from the input
  // frequency passes almost nothing (0.4 % of a 50 Hz input at f_min 0.5 Hz),
  // and an output gate froze such an FLL for good, although e * beta still
  // pulls it the right way. A DC input is no reason to freeze either: the DC
  // hold below stops its pull.
  // While the input is mostly DC (its DC estimate exceeds its AC content: DC
  // magnetisation), hold the downward pull: the DC term k d^2 of e*beta only
  // ever pulls the frequency down, while a start from a low f_init (the input
  // a few Hz, the SOGI still settling, which can look DC-dominated too) must
  // be free to climb.
  const double dc = gate_.dc();
  // A DC estimate that changes sign is a slow AC input, not DC: a SOGI far
  // above the input (an FLL at f_max, a 5 Hz input) sees it through the
  // 30 Hz DC estimator as a slowly swinging DC, and the hold kept the FLL
  // from coming down. Each sign change (hysteresis min_amplitude / 2) opens
  // the hold for 1 / (2 f_min), half the period of the slowest input the FLL
  // may track.
  const double h = 0.5 * config_.min_amplitude;
  const int sign = dc > h ? 1 : (dc < -h ? -1 : dc_sign_);
  if (dc_sign_ != 0 && sign != dc_sign_) since_dc_flip_ = 0.0;
  else since_dc_flip_ += dt;
  dc_sign_ = sign;
  const bool dc_dominated = dc * dc > ac * ac && since_dc_flip_ > 0.5 / config_.f_min;
  // The SOGI output gate stays as before for a start (vf-reduced-speed's
  // inrush: opening it on the input at once raised the start current from
  // 3.3 to 4.05 A); only an input that has carried signal for a net 0.25 s while
  // the output stays small (an FLL far off the input) opens it.
  const bool input_present = ac * ac + dc * dc >= config_.min_amplitude * config_.min_amplitude;
  // (counted down, not reset, in gaps: a slow input dips at each zero crossing)
  input_time_ = std::clamp(input_time_ + (input_present ? dt : -dt), 0.0, 1.0);
  bool gated = !input_present || (amp < config_.min_amplitude && input_time_ < 0.25);
  if (!gated) {
    // Normalised gain k w Gamma / |v_ab|^2 makes the linearised loop
    // dw/dt = -Gamma (w - w_in), independent of the signal amplitude. Far
    // from the input frequency |v_ab| is small too (about k w / w_in of the
    // input above it), and e * beta shrinks with it: the pull stays about
    // Gamma w / 2 towards the input, so an FLL at a clamp comes back in a few
    // 1 / Gamma. The floor on |v_ab| is therefore relative to the input's
    // AC content (1e-3 of it), not to min_amplitude, which slowed that return
    // 100-fold for a 0.1 A input.
    const double norm = std::max({amp2, floor_, 1e-6 * (ac * ac + dc * dc)});
    const double g = config_.k * omega_ * config_.gamma / norm;
    const double dw = -dt * g * e * ab[1];
    gated = dc_dominated && dw < 0.0;
    if (!gated) omega_ = std::clamp(omega_ + dw, kTwoPi * config_.f_min, kTwoPi * config_.f_max);
  }
  last_.alpha = ab[0];
  last_.beta = ab[1];
  last_.omega = omega_;
  last_.frequency = omega_ / kTwoPi;
  last_.amplitude = amp;
  last_.theta = std::atan2(ab[1], ab[0]);
  last_.error = e;
  last_.ac_amplitude = ac;
  last_.gated = gated;
  last_.rejected = false;
  return last_;
}

}  // namespace drivebench::core
