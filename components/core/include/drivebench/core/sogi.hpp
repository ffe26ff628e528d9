#pragma once
// Second-order generalised integrator (SOGI) and the SOGI frequency-locked
// loop (SOGI-FLL) of thesis chapter 3, on one phase signal.
//
//   alpha(s)/v(s) = k w s / (s^2 + k w s + w^2)   (band-pass, in phase at w)
//   beta(s)/v(s)  = k w^2 / (s^2 + k w s + w^2)   (low-pass, 90 deg lag at w)
//   FLL: dw/dt = -gamma e beta, e = v - alpha, gamma = k w Gamma / |v_ab|^2
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

/// One SOGI unit with an externally supplied centre pulsation.
///
/// Discretisation: Tustin (trapezoidal) of the 2x2 state equations
///   d alpha/dt = w (k (v - alpha) - beta),  d beta/dt = w alpha
/// with frequency pre-warping (w T/2 -> tan(w T/2)). Pre-warping puts the
/// discrete resonance exactly at w and makes beta/alpha = -j exactly at the
/// centre frequency, so the quadrature output keeps unit gain and 90 deg at
/// any w below Nyquist (forward Euler or an unwarped Tustin would be off by
/// about (wT)^2/12, i.e. 0.3 % at 100 Hz and 10 kHz, plus a phase error).
/// The output at sample n uses v[n] (no one-sample delay).
class Sogi {
 public:
  struct Coefficients {
    double m11, m12, m21, m22;  ///< state transition
    double n1, n2;              ///< gains on (v[n] + v[n-1])
  };

  explicit Sogi(double k = 0.8) : k_(k) {}
  double k() const { return k_; }
  void set_k(double k) { k_ = k; }
  void reset() { alpha_ = beta_ = v_prev_ = 0.0; }

  /// Coefficients for pulsation w (rad/s) and step dt (s); w*dt is capped below Nyquist.
  Coefficients coefficients(double w, double dt) const;
  /// Advances with the given coefficients (lets several units share one tan()).
  AlphaBeta step(double v, const Coefficients& c) {
    const double u = v + v_prev_;
    const double a = c.m11 * alpha_ + c.m12 * beta_ + c.n1 * u;
    const double b = c.m21 * alpha_ + c.m22 * beta_ + c.n2 * u;
    alpha_ = a;
    beta_ = b;
    v_prev_ = v;
    return {a, b};
  }
  AlphaBeta step(double v, double w, double dt) { return step(v, coefficients(w, dt)); }

  /// Part of the next alpha that does not depend on the next input v[n]:
  /// alpha[n] = free_alpha(c) + c.n1 * v[n]. Used to solve the decoupling
  /// network of MESOGI without a one-sample delay.
  double free_alpha(const Coefficients& c) const { return c.m11 * alpha_ + c.m12 * beta_ + c.n1 * v_prev_; }

  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  double previous_input() const { return v_prev_; }
  /// Multiplies the state (alpha, beta) by s: an extra decay of the output.
  void scale_state(double s) {
    alpha_ *= s;
    beta_ *= s;
  }

 private:
  double k_;
  double alpha_ = 0.0, beta_ = 0.0, v_prev_ = 0.0;
};

struct SogiFllConfig {
  double k = 0.4;             ///< SOGI damping gain (chapter 3: 0.4, Table 4.2: 0.8)
  double gamma = 40.0;        ///< normalised FLL gain Gamma, 1/s (chapter 3: 40, Table 4.2: 50)
  double f_min = 0.5;         ///< Hz, lower clamp of the FLL
  double f_max = 200.0;       ///< Hz, upper clamp of the FLL
  double f_init = 50.0;       ///< Hz, start frequency after reset
  double min_amplitude = 0.05;  ///< input units; below this input level (AC content and DC) the FLL frequency is frozen
  /// rad/s, cut-off of the gate's DC and mean-square estimates (see SogiFll)
  double gate_cutoff = kTwoPi * 30.0;

  /// Chapter 4's gains (Table 4.2: k 0.8, Gamma 50 1/s), everything else as above.
  static SogiFllConfig table_4_2() {
    SogiFllConfig c;
    c.k = 0.8;
    c.gamma = 50.0;
    return c;
  }
};

struct SogiFllOutput {
  double alpha = 0.0;       ///< in-phase estimate of the fundamental
  double beta = 0.0;        ///< quadrature estimate (lags alpha by 90 deg)
  double omega = 0.0;       ///< estimated pulsation (unsigned), rad/s
  double frequency = 0.0;   ///< omega / 2 pi, Hz
  double amplitude = 0.0;   ///< sqrt(alpha^2 + beta^2)
  double theta = 0.0;       ///< atan2(beta, alpha): angle of the fundamental (input = A cos theta)
  double error = 0.0;       ///< v - alpha
  double ac_amplitude = 0.0;  ///< AC content of the input seen by the DC hold (see SogiFll)
  bool gated = false;       ///< true when the FLL was frozen (small output, or a DC hold)
  bool rejected = false;    ///< true when this sample was non-finite and skipped
};

/// The gate estimates of SogiFll's DC hold and MesogiFll's gate: step(e) returns 2 LPF((e - d)^2), the power of the input the SOGI does not
/// pass; dc() is d = LPF(e) (Tustin, like the ESOGI's; exact first-order step
/// for the mean square).
class FllGate {
 public:
  void reset() { dc_ = e_prev_ = ms_ = 0.0; }
  double step(double e, double cutoff, double dt) { return step(e, cutoff, cutoff, dt); }
  /// dc_cutoff for d, cutoff for the mean square (rad/s).
  double step(double e, double dc_cutoff, double cutoff, double dt) {
    const double h = 0.5 * dc_cutoff * dt;
    dc_ = ((1.0 - h) * dc_ + h * (e + e_prev_)) / (1.0 + h);
    e_prev_ = e;
    const double r = e - dc_;
    if (cutoff * dt != x_) {  // exp() only when the step changes
      x_ = cutoff * dt;
      a_ = 1.0 - std::exp(-x_);
    }
    ms_ += a_ * (r * r - ms_);
    return 2.0 * ms_;
  }
  double dc() const { return dc_; }

 private:
  double dc_ = 0.0, e_prev_ = 0.0, ms_ = 0.0;
  double x_ = -1.0, a_ = 0.0;  ///< cached cutoff * dt and its step coefficient
};

/// SOGI-FLL with the normalised FLL gain. The FLL integrator is forward Euler
/// (its bandwidth Gamma is ~1/200 of the sampling rate, so Euler is exact
/// enough and keeps the loop explicit).
///
/// Amplitude gate: the FLL is frozen while the input's level, sqrt(ac^2 + d^2)
/// with ac and d below, is under min_amplitude (no signal), or while the SOGI
/// output is under it and the input has carried signal for less than a net
/// 0.25 s (a start keeps the output gate; see step()), and its downward
/// pull is held while the input is mostly DC:
///   |d| > ac,  ac^2 = alpha^2 + (beta - k d)^2 + 2 LPF((e - d)^2),
///   d = LPF(e),  e = v - alpha
/// (first-order LPFs: d at min(gate_cutoff, w / 4), the mean square at
/// gate_cutoff). ac is the input's AC content: the SOGI output without the DC
/// that a DC input leaves in beta (beta has DC gain k), plus the power the
/// SOGI does not pass. A DC input (the DC magnetisation of a FOC or DTC
/// start) is caught within about 15 ms at 50 Hz, long before the SOGI has
/// settled. Without it the DC term k d^2 of e*beta (always > 0) pulled the
/// frequency from 50 Hz to f_min in 0.15 s (foc-speed-steps: 99.7 % estimator
/// error). Only the downward pull is held: a start from a low f_init, where
/// the input is a few Hz and the SOGI still settling, can look DC-dominated
/// too, and must stay free to climb (vf-reduced-speed starts at 1 Hz). A DC
/// estimate that changes sign is slow AC, not DC: each sign change opens the
/// hold for 1 / (2 f_min). A 10 % offset on a sinusoid (Table 4.3) leaves the
/// hold open, so the thesis' DC ripple of SOGI-FLL is unchanged, and alpha and
/// beta are the plain SOGI's.
///
/// Recovery from a clamp: far from the input frequency e*beta still pulls
/// the right way, about Gamma w / 2 with the normalised gain, because |v_ab|
/// and e*beta shrink together. Opening the output gate (the SOGI output is
/// 0.4 % of a 50 Hz input at 0.5 Hz) after 0.25 s of input, a floor on |v_ab|^2 relative to
/// the input (1e-6 of its power), and the sign-change release of the DC hold
/// bring an FLL at f_min back to 50 Hz within about 0.3 s, or one at f_max
/// back to 5 Hz within 0.12-0.74 s (tests/core/test_fll_gate.cpp).
class SogiFll {
 public:
  /// throws std::invalid_argument for an invalid config
  explicit SogiFll(const SogiFllConfig& config = {});
  void reset();
  SogiFllOutput step(double v, double dt);

  const SogiFllConfig& config() const { return config_; }
  double omega() const { return omega_; }
  std::uint32_t rejected_samples() const { return rejected_; }

 private:
  SogiFllConfig config_;
  Sogi sogi_;
  double omega_ = 0.0;
  double pending_dt_ = 0.0;  ///< time of skipped samples, added to the next good step
  FllGate gate_;
  double floor_ = 1e-12;     ///< absolute floor of |v_ab|^2 in the normalised gain
  double input_time_ = 0.0;  ///< net s the input has carried signal (>= min_amplitude), in [0, 1]
  int dc_sign_ = 0;          ///< sign of the DC estimate (0: not past the hysteresis yet)
  double since_dc_flip_ = 0.0;  ///< s since the DC estimate last changed sign (slow AC, not DC)
  std::uint32_t rejected_ = 0;
  SogiFllOutput last_{};
};

/// Floor of |ab|^2 in the normalised FLL gain: (min_amplitude / 10)^2, at least 1e-12.
inline double fll_normalisation_floor(double min_amplitude) {
  return std::max(1e-12, 1e-2 * min_amplitude * min_amplitude);
}



/// Problems with a SOGI-FLL config (empty when valid).
std::vector<std::string> validate(const SogiFllConfig& c);

}  // namespace drivebench::core
