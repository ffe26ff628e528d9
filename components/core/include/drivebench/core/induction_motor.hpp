#pragma once
// Induction motor in the stationary (alpha-beta) frame, flux-linkage states.
//
// Clarke scaling: AMPLITUDE-INVARIANT (2/3), so a balanced phase set of peak X
// is an alpha-beta vector of magnitude X; powers carry a factor 3/2.
// States: stator flux psi_s, rotor flux psi_r (referred to the stator, seen
// from the stator frame), mechanical speed omega_m (rad/s) and angle theta_m.
//   d psi_s/dt = v_s - Rs i_s
//   d psi_r/dt = -Rr i_r + j omega_r psi_r,        omega_r = p omega_m
//   [psi_s; psi_r] = [Ls M; M Lr] [i_s; i_r]
//   Te = 3/2 p (psi_sa i_sb - psi_sb i_sa)
//   J d omega_m/dt = Te - T_load - Cf omega_m,     d theta_m/dt = omega_m
// Discretisation: classic fourth-order Runge-Kutta, one call per sub-step.
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct InductionMotorState {
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< Wb
  AlphaBeta psi_r = AlphaBeta::Zero();  ///< Wb
  double omega_m = 0.0;                 ///< mechanical rad/s
  double theta_m = 0.0;                 ///< mechanical rad, unwrapped
};

class InductionMotor {
 public:
  /// Throws std::invalid_argument when validate(params) reports a problem.
  explicit InductionMotor(const MotorParameters& params);

  void reset();  ///< de-energised, at rest, theta_m = 0
  const InductionMotorState& state() const { return x_; }
  void set_state(const InductionMotorState& x) { x_ = x; }
  const MotorParameters& parameters() const { return p_; }

  /// Imposed-speed (dynamometer) mode: omega_m is held at its present value
  /// (set it with set_state), the load torque argument is ignored and
  /// theta_m advances at omega_m.
  void set_speed_held(bool held) { speed_held_ = held; }
  bool speed_held() const { return speed_held_; }

  /// One RK4 sub-step of length h with the stator voltage constant over it.
  void integrate(const AlphaBeta& v_s, double t_load, double h) { integrate(v_s, v_s, v_s, t_load, h); }
  /// One RK4 sub-step with the stator voltage given at t, t + h/2 and t + h
  /// (exact RK4 of the non-autonomous system, e.g. an ideal sinusoidal supply).
  void integrate(const AlphaBeta& v_start, const AlphaBeta& v_mid, const AlphaBeta& v_end, double t_load,
                 double h);
  /// One RK4 sub-step with the stator open-circuited (inverter disabled, all
  /// switches open): i_s = 0, psi_s = M/Lr psi_r, Te = 0, the rotor flux
  /// decays with Lr/Rr while the shaft coasts under load and friction.
  void integrate_open_stator(double t_load, double h);
  /// Sets i_s = 0 at once (psi_s = M/Lr psi_r, psi_r continuous). The plant
  /// uses it only to remove the rounding residual once the freewheeling
  /// currents have reached zero; a trip itself goes through the diodes.
  void open_stator();

  /// What one partly clamped sub-step applied at the terminals.
  struct SubstepFlow {
    AlphaBeta v_mean = AlphaBeta::Zero();  ///< mean stator voltage over the sub-step (RK4 weights), V
    double p_in = 0.0;                     ///< mean input power 3/2 v_s.i_s (RK4 weights), W
  };
  /// One RK4 sub-step with the stator voltage partly imposed by the terminals
  /// (inverter switches off, diodes conducting): v_s = v_fixed + n (n.e),
  /// where n is the unit alpha-beta direction of ONE open phase (its diode
  /// blocks; n = 0 when all three phases conduct) and n.e = n.(Rs i_s + M/Lr
  /// d psi_r/dt) is the terminal voltage that keeps n.i_s constant, i.e. the
  /// open phase's current at zero. RK4 keeps that linear invariant exactly.
  /// v_fixed must be orthogonal to n.
  SubstepFlow integrate_partly_open(const AlphaBeta& v_fixed, const AlphaBeta& n, double t_load, double h);
  /// Removes the component of i_s along the unit direction n (a phase whose
  /// diode has just blocked) by moving psi_s along n; the step is only the
  /// tiny residual left by the zero-crossing search.
  void zero_current_along(const AlphaBeta& n);

  AlphaBeta stator_current() const;
  AlphaBeta rotor_current() const;
  double torque() const;  ///< electromagnetic torque, N m
  /// Energy stored in the inductances, 3/4 (psi_s.i_s + psi_r.i_r) (amplitude-invariant), J.
  double magnetic_energy() const;
  double kinetic_energy() const { return 0.5 * p_.J * x_.omega_m * x_.omega_m; }
  /// Copper losses 3/2 (Rs |i_s|^2 + Rr |i_r|^2), W.
  double copper_losses() const;

 private:
  struct Coefficients {
    double a_ss, a_sr, a_rs, a_rr;  // i_s = a_ss psi_s - a_sr psi_r, i_r = a_rr psi_r - a_rs psi_s
    double Rs, Rr, p, kt, inv_J, Cf, m_over_lr;
  };
  MotorParameters p_;
  Coefficients c_{};
  InductionMotorState x_;
  bool speed_held_ = false;
};

}  // namespace drivebench::core
