#pragma once
// Induction motor in a synchronously rotating (d, q) frame: an independent
// formulation used to cross-check InductionMotor (alpha-beta).
// Clarke AMPLITUDE-INVARIANT; the frame angle theta_f advances at the frame
// pulsation w_f given with each sub-step (exactly: theta_f += w_f h).
//   d psi_s/dt = v_s - Rs i_s - j w_f psi_s
//   d psi_r/dt = -Rr i_r - j (w_f - p omega_m) psi_r
//   Te = 3/2 p (psi_ds i_qs - psi_qs i_ds)
//   J d omega_m/dt = Te - T_load - Cf omega_m
// Discretisation: classic RK4 with w_f and v_dq held over the sub-step (for a
// sinusoidal supply at w_f, v_dq is then exactly constant).
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct MotorDqState {
  Dq psi_s = Dq::Zero();
  Dq psi_r = Dq::Zero();
  double omega_m = 0.0;
  double theta_m = 0.0;
  double theta_frame = 0.0;  ///< electrical angle of the d axis, rad (unwrapped)
};

class MotorDqModel {
 public:
  explicit MotorDqModel(const MotorParameters& params);  ///< throws std::invalid_argument
  void reset() { x_ = MotorDqState{}; }
  const MotorDqState& state() const { return x_; }
  void set_state(const MotorDqState& x) { x_ = x; }
  void integrate(const Dq& v_dq, double w_frame, double t_load, double h);

  Dq stator_current() const;
  Dq rotor_current() const;
  double torque() const;
  /// The stator flux seen from the stationary frame.
  AlphaBeta stator_flux_alpha_beta() const { return inverse_park(x_.psi_s, x_.theta_frame); }
  AlphaBeta rotor_flux_alpha_beta() const { return inverse_park(x_.psi_r, x_.theta_frame); }

 private:
  MotorParameters p_;
  double d_ = 0.0;  // Ls Lr - M^2
  MotorDqState x_;
};

}  // namespace drivebench::core
