#pragma once
// Classical rotor-flux MRAS speed observer (Schauder), the baseline estimator.
//
// Reference model (voltage model, from the stator flux estimate):
//   psi_r^v = Lr/M (psi_s - sigma Ls i_s)
// Adjustable model (current model, stationary frame, electrical speed w_r):
//   d psi_r^i/dt = M/Tr i_s + (-1/Tr + j w_r) psi_r^i,   Tr = Lr/Rr
// discretised exactly for an i_s held at its mid-step value (average of two samples) (complex pole
// lambda = -1/Tr + j w_r: psi[n] = e^{lambda T} psi[n-1] + (e^{lambda T} - 1)/lambda M/Tr i_s).
// Adaptation: w_r = (Kp + Ki/s) eps with eps = cross(psi_r^i, psi_r^v) / |psi_r^v|^2
// (normalised, so the gains do not depend on the flux level); the integral is
// forward Euler. A lagging adjustable flux (w_r too small) gives eps > 0.
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct MrasConfig {
  double kp = 100.0;      ///< rad/s per unit of normalised error
  double ki = 20000.0;    ///< rad/s^2 per unit
  double omega_max = kTwoPi * 400.0;  ///< clamp of |w_r|, electrical rad/s
  double min_flux = 0.05;  ///< Wb; below this reference flux the adaptation is frozen
};

struct MrasOutput {
  double omega_r = 0.0;  ///< electrical rotor speed, rad/s (signed)
  double omega_m = 0.0;  ///< mechanical, rad/s
  AlphaBeta psi_r_reference = AlphaBeta::Zero();   ///< Wb
  AlphaBeta psi_r_adjustable = AlphaBeta::Zero();  ///< Wb
  double error = 0.0;    ///< normalised cross-product error
};

class Mras {
 public:
  Mras(const MotorParameters& motor, const MrasConfig& config = {});
  void reset();
  /// psi_s: stator flux estimate (Wb); i_s: stator current (A), both amplitude-invariant alpha-beta.
  MrasOutput step(const AlphaBeta& psi_s, const AlphaBeta& i_s, double dt);

 private:
  MotorParameters motor_;
  MrasConfig config_;
  AlphaBeta psi_adj_ = AlphaBeta::Zero();
  AlphaBeta i_prev_ = AlphaBeta::Zero();
  double integral_ = 0.0;
  double omega_r_ = 0.0;
};

}  // namespace drivebench::core
