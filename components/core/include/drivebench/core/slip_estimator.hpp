#pragma once
// Slip from torque and stator flux (thesis eq. 4.17-4.22), re-derived for the
// amplitude-invariant convention (|psi_s| = PEAK phase flux linkage).
//
// Derivation (steady state, stationary frame, space vectors = peak phasors):
//   psi_s = Ls i_s + M i_r,  psi_r = M i_s + Lr i_r,  0 = Rr i_r + j w_sl psi_r
// with w_sl = g w_s. Eliminating i_s: psi_r = (M/Ls) psi_s + sigma Lr i_r, so
//   i_r = -j w_sl (M/Ls) psi_s / (Rr + j w_sl sigma Lr).
// Te = 3/2 p Im(conj(psi_s) i_s) = -3/2 p (M/Ls) Im(conj(psi_s) i_r)
//    = 3/2 p (M/Ls)^2 |psi_s|^2 w_sl Rr / (Rr^2 + (w_sl sigma Lr)^2).
// Multiplying through by (Ls/M)^4 with R'r = Rr (Ls/M)^2, N' = sigma Lr (Ls/M)^2:
//   Te = 3/2 p |psi_s|^2 R'r w_sl / (R'r^2 + w_sl^2 N'^2)
// i.e. eq. 4.18 with 3 -> 3/2 because |psi_s| is a peak value (the thesis'
// factor 3 goes with an RMS flux). It is exact (Rs does not appear, since the
// stator flux is used, not the terminal voltage). As a quadratic in g:
//   a g^2 + b g + c = 0,  a = Te w_s^2 N'^2,  b = -3/2 p R'r w_s |psi_s|^2,  c = Te R'r^2
// and the stable-branch root g1 = (-b - sqrt(b^2 - 4ac)) / 2a (eq. 4.22) is
// evaluated in the cancellation-free form 2c / (-b + sqrt(b^2 - 4ac)), which
// is regular at Te = 0. It is solved for w_sl directly (odd in Te, so
// generating and reverse rotation come out with the right sign); beyond the
// breakdown torque (negative discriminant) the breakdown slip is returned.
// Speed (eq. 4.24): omega_m = (1 - g) w_s / p = (w_s - w_sl) / p.
#include "drivebench/core/motor_parameters.hpp"

namespace drivebench::core {

struct SlipEstimate {
  double omega_sl = 0.0;  ///< slip pulsation, electrical rad/s (signed like Te)
  double slip = 0.0;      ///< g = omega_sl / omega_s (0 when omega_s = 0)
  double omega_m = 0.0;   ///< mechanical speed, rad/s, eq. 4.24
  bool beyond_breakdown = false;  ///< torque above what this flux can produce
};

class SlipEstimator {
 public:
  explicit SlipEstimator(const MotorParameters& motor);
  /// te: N m; psi_s: |stator flux|, Wb (peak, amplitude-invariant); omega_s: signed stator pulsation, rad/s.
  SlipEstimate estimate(double te, double psi_s, double omega_s) const;
  /// Torque of the steady-state model for a slip pulsation (the forward formula, for checks).
  double torque(double omega_sl, double psi_s) const;
  double r_r_prime() const { return rr_; }
  double n_prime() const { return n_; }

 private:
  int p_;
  double rr_;  ///< R'r = Rr (Ls/M)^2
  double n_;   ///< N' = sigma Lr (Ls/M)^2
};

}  // namespace drivebench::core
