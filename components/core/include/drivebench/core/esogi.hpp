#pragma once
// Enhanced SOGI (ESOGI) of thesis eq. 4.16: a SOGI plus a first-order
// low-pass estimate of the DC offset, used to make the quadrature output DC-free.
//
//   i_alpha = k w s / (s^2 + k w s + w^2) i                  (plain SOGI band-pass)
//   i_dc    = w_f / (s + w_f) (i - i_alpha)                   (LPF of the SOGI error)
//   i_beta  = beta_sogi - k i_dc
//           = k s (w^2 - w_f s) / ((s + w_f)(s^2 + k w s + w^2)) i
// The last line is exactly eq. 4.16: the plain SOGI beta has DC gain k, and
// subtracting k times the estimated DC cancels it (zero DC gain) while leaving
// unit gain and -90 deg at s = j w (check: (w - j w_f)/(j w + w_f) = -j).
// Discretisation: the SOGI part is the pre-warped Tustin of Sogi; the LPF is
// Tustin too (w_f is far below Nyquist, so no pre-warping is needed).
#include <algorithm>

#include "drivebench/core/sogi.hpp"

namespace drivebench::core {

struct EsogiOutput {
  double alpha = 0.0;  ///< in-phase fundamental
  double beta = 0.0;   ///< DC-free quadrature fundamental
  double dc = 0.0;     ///< estimated DC offset of the input
};

class Esogi {
 public:
  explicit Esogi(double k = 0.8, double omega_f = kTwoPi * 30.0) : sogi_(k), omega_f_(omega_f) {}
  void reset() {
    sogi_.reset();
    dc_ = x_prev_ = 0.0;
  }
  /// Advances with SOGI coefficients c (centre pulsation already applied).
  EsogiOutput step(double v, const Sogi::Coefficients& c, double dt) {
    const AlphaBeta ab = sogi_.step(v, c);
    const double x = v - ab[0];
    const double h = 0.5 * omega_f_ * dt;
    dc_ = ((1.0 - h) * dc_ + h * (x + x_prev_)) / (1.0 + h);
    x_prev_ = x;
    return {ab[0], ab[1] - sogi_.k() * dc_, dc_};
  }
  EsogiOutput step(double v, double w, double dt) { return step(v, sogi_.coefficients(w, dt), dt); }

  const Sogi& sogi() const { return sogi_; }
  double k() const { return sogi_.k(); }
  double omega_f() const { return omega_f_; }
  /// Changes the DC-estimator cut-off between steps (frequency-scaled use, MesogiFllConfig::omega_f_ratio).
  void set_omega_f(double omega_f) { omega_f_ = omega_f; }
  /// Frequency-scaled cut-off: min(omega_f_max, ratio x w) when ratio > 0; ratio 0 leaves it as it is.
  /// MesogiFll and StatorFluxEstimator share it (omega_f_ratio in their configs).
  void scale_omega_f(double omega_f_max, double ratio, double w) {
    if (ratio > 0.0) omega_f_ = std::min(omega_f_max, ratio * w);
  }
  double dc() const { return dc_; }

 private:
  Sogi sogi_;
  double omega_f_;
  double dc_ = 0.0, x_prev_ = 0.0;
};

}  // namespace drivebench::core
