#pragma once
// Stator flux by the voltage model psi_s = integral(v_s - Rs i_s) (thesis eq. 4.9)
// and torque Te = 3/2 p cross(psi_s, i_s) (eq. 4.13, amplitude-invariant Clarke).
//
// Drift-free integrator: an ESOGI per axis tuned to the (unsigned) stator
// pulsation w. The ESOGI quadrature output of a sinusoid E cos(w t) is
// E sin(w t), which is exactly w times its integral, so psi_x = beta_x / w.
// Because the ESOGI beta has zero DC gain (see esogi.hpp), a DC offset in the
// measured current or voltage gives no flux offset and no drift, and there is
// no magnitude/phase error at the fundamental (unlike a plain low-pass
// "integrator", which needs a compensation). It holds for either direction of
// rotation since each axis is integrated separately. The price: harmonics of
// e are attenuated (band-pass), and the estimate follows frequency changes
// with the SOGI dynamics (time constant about 2/(k w)).
#include "drivebench/core/esogi.hpp"
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct StatorFluxEstimatorConfig {
  double Rs = 12.5;                  ///< ohm
  int pole_pairs = 2;
  double k = 1.0;                    ///< gain of the integrating ESOGIs
  double omega_f = kTwoPi * 30.0;    ///< rad/s, their DC-estimator cut-off
  double omega_min = kTwoPi * 0.5;   ///< rad/s, floor of the pulsation used (1/w)
};

struct StatorFluxOutput {
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< Wb (amplitude-invariant: |psi_s| = phase peak flux linkage)
  double magnitude = 0.0;                ///< |psi_s|, Wb
  double te = 0.0;                       ///< N m, 3/2 p cross(psi_s, i_s)
  AlphaBeta emf = AlphaBeta::Zero();     ///< v_s - Rs i_s, V
};

class StatorFluxEstimator {
 public:
  explicit StatorFluxEstimator(const StatorFluxEstimatorConfig& config);
  StatorFluxEstimator(const MotorParameters& motor, double k, double omega_f);
  void reset();
  /// v_s, i_s: amplitude-invariant alpha-beta voltage and current; omega: |stator pulsation|, rad/s.
  StatorFluxOutput step(const AlphaBeta& v_s, const AlphaBeta& i_s, double omega, double dt);
  const StatorFluxEstimatorConfig& config() const { return config_; }

 private:
  StatorFluxEstimatorConfig config_;
  Esogi alpha_axis_, beta_axis_;
};

}  // namespace drivebench::core
