#pragma once
// Per-phase parameters of the star-equivalent induction motor (SI units).
#include <string>
#include <vector>

namespace drivebench::core {

struct MotorParameters {
  std::string name = "thesis-classic";
  // Nameplate (used for limits, V/f and scaling; not by the model equations).
  double rated_power = 550.0;       ///< W
  double rated_voltage = 230.0;     ///< V RMS, phase (star)
  double rated_current = 1.43;      ///< A RMS, phase (star, 400 V)
  double rated_speed = 1390.0 * 2.0 * 3.14159265358979323846 / 60.0;  ///< mechanical rad/s
  double rated_frequency = 50.0;    ///< Hz
  int pole_pairs = 2;
  // Equivalent circuit (thesis Table A.1).
  double Rs = 12.5;    ///< stator resistance, ohm
  double Rr = 10.64;   ///< rotor resistance referred to the stator, ohm
  double Ls = 0.71;    ///< stator self inductance, H
  double Lr = 0.71;    ///< rotor self inductance, H
  double M = 0.66;     ///< magnetising (mutual) inductance, H
  // Mechanics.
  double J = 0.0023;   ///< rotor inertia, kg m^2
  double Cf = 0.0008;  ///< viscous friction, N m s/rad

  double sigma() const { return 1.0 - M * M / (Ls * Lr); }  ///< leakage coefficient
  double rated_flux() const;  ///< stator flux magnitude (Wb, amplitude-invariant) at rated V/f
};

/// Returns human-readable problems ("Rs must be > 0 (got -1)"); empty when valid.
/// Checks positivity and M^2 < Ls*Lr (a physically realisable coupling).
std::vector<std::string> validate(const MotorParameters& p);

}  // namespace drivebench::core
