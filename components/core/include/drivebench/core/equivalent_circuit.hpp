#pragma once
// Steady-state per-phase T equivalent circuit of the induction motor under a
// balanced sinusoidal supply (RMS phasors of the star-equivalent phase):
//   Zs = Rs + j ws (Ls - M),  Zm = j ws M,  Zr = Rr / s + j ws (Lr - M)
//   Is = V / (Zs + Zm || Zr),  air-gap power Pag = 3 Re(V Is*) - 3 Rs |Is|^2
//   Te = p Pag / ws  (no division by the slip, so s = 0 is regular).
// The rotor branch is used as an admittance Yr = s / (Rr + j s ws (Lr - M)).
// Mechanical output at the shaft: (Te - Cf Omega) Omega.
#include <vector>

#include "drivebench/core/motor_parameters.hpp"

namespace drivebench::core {

struct OperatingPoint {
  double speed = 0.0;          ///< mechanical rad/s
  double slip = 0.0;           ///< (ws - p Omega) / ws
  double torque = 0.0;         ///< electromagnetic torque, N m
  double shaft_torque = 0.0;   ///< Te - Cf Omega, N m
  double current_rms = 0.0;    ///< stator phase current, A RMS
  double power_factor = 0.0;   ///< cos(phi), negative when generating
  double input_power = 0.0;    ///< 3 phases, W
  double copper_losses = 0.0;  ///< stator + rotor, W
  double friction_losses = 0.0;  ///< Cf Omega^2, W
  double output_power = 0.0;   ///< shaft, W
  double efficiency = 0.0;     ///< output / input when both > 0 (motoring), else 0
};

class EquivalentCircuit {
 public:
  /// Throws std::invalid_argument when validate(params) reports a problem.
  explicit EquivalentCircuit(const MotorParameters& params);
  /// Operating point at mechanical speed omega_m for a supply of v_rms (phase) at f (Hz, > 0).
  OperatingPoint at_speed(double v_rms, double f, double omega_m) const;
  /// Steady speed (rad/s) on the stable branch (between breakdown and
  /// synchronous speed) where Te - Cf Omega = t_load; throws std::domain_error
  /// when t_load exceeds the breakdown torque.
  double speed_for_load(double v_rms, double f, double t_load) const;
  /// Speed of maximum torque (breakdown), rad/s, for the supply.
  double breakdown_speed(double v_rms, double f) const;

 private:
  MotorParameters p_;
};

}  // namespace drivebench::core
