#pragma once
// Offline identification of the equivalent-circuit and mechanical parameters
// from the classical tests of thesis section 2.3, with THESIS-NOTES'
// corrections (compute Ls from the inputs; fit the loss line; the mechanical
// loss used for J may be supplied by the user).
//
// Conventions: star-connected motor, per-phase quantities of the star
// equivalent; powers are three-phase totals as read on a power analyser.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivebench/core/motor_parameters.hpp"

namespace drivebench::core {

struct NoLoadPoint {
  double voltage = 0.0;  ///< V0, V RMS (the thesis' abscissa is V0^2)
  double current = 0.0;  ///< I0, A RMS
  double power = 0.0;    ///< P0, W (three-phase total)
};

struct IdentificationMeasurements {
  std::string name;  ///< name for the identified motor (optional; empty = keep the base motor's)
  // Two-phase DC test (eq. 2.17): E across two star phases in series.
  double dc_voltage = 0.0;   ///< E, V
  double dc_current = 0.0;   ///< I, A
  // No-load test at rated voltage (eq. 2.18/2.19).
  double no_load_voltage = 0.0;          ///< U, V RMS phase (the thesis uses 230 V)
  double no_load_reactive_power = 0.0;   ///< Q0, VAR (three-phase)
  double frequency = 50.0;               ///< supply frequency f, Hz (omega = 2 pi f)
  /// Ls measured directly (e.g. LCR meter, thesis: 0.71 H). When given it is the
  /// Ls used for M and the result; the no-load Ls is still computed and reported.
  std::optional<double> stator_inductance_measured;
  // No-load sweep (Table 2.1): P_f = P0 - Rs I0^2 fitted against V0^2.
  std::vector<NoLoadPoint> no_load_sweep;
  /// Mechanical loss P_mec, W, used for J (thesis: 21 W). Absent: the fit's intercept.
  std::optional<double> mechanical_loss;
  // Blocked-rotor test (eq. 2.20-2.26).
  double blocked_voltage = 0.0;          ///< V_cc, V (reported only; not used by the formulas)
  double blocked_current = 0.0;          ///< I_cc, A
  double blocked_power = 0.0;            ///< P_cc, W
  double blocked_reactive_power = 0.0;   ///< Q_cc, VAR
  // Deceleration test (eq. 2.31/2.32).
  double deceleration_speed = 0.0;       ///< omega at which the tangent is drawn, mech rad/s
  double deceleration_slope = 0.0;       ///< |dOmega/dt| there, rad/s^2 (magnitude)
  double deceleration_interval = 0.0;    ///< characteristic time dt of the run-down, s
};

/// Least-squares straight line y = slope x + intercept with its residuals.
struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  std::vector<double> residuals;  ///< y_i - (slope x_i + intercept)
  double rms_residual = 0.0;
  double r_squared = 0.0;
};

/// Ordinary least squares; throws std::invalid_argument for fewer than two points
/// or all-equal x.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

struct IdentificationResult {
  double Rs = 0.0;             ///< ohm, E / (2 I)
  double Ls_no_load = 0.0;     ///< H, 3 U^2 / (Q0 omega)
  double Ls = 0.0;             ///< H used (measured if given, else Ls_no_load)
  double Lr = 0.0;             ///< H, = Ls (the thesis assumes Ls = Lr)
  double Req = 0.0;            ///< ohm, Pcc / Icc^2
  double Rr = 0.0;             ///< ohm, Req - Rs
  double Leq = 0.0;            ///< H, Qcc / (3 omega (Icc/sqrt3)^2)
  double M = 0.0;              ///< H, sqrt(Ls^2 - Leq Ls)
  double coupling = 0.0;       ///< k = M / sqrt(Ls Lr)
  std::vector<double> no_load_stator_joule_losses;   ///< P_js = Rs I0^2 per sweep point, W
  std::vector<double> no_load_iron_mech_losses;      ///< P_f = P0 - P_js per sweep point, W
  std::vector<double> no_load_voltage_squared;       ///< V0^2, V^2
  LineFit loss_fit;                                  ///< P_f against V0^2 (slope W/V^2, intercept W)
  double mechanical_loss = 0.0;  ///< W used for J
  bool mechanical_loss_from_fit = false;
  double J = 0.0;              ///< kg m^2, P_mec / (omega dOmega/dt)
  double Cf = 0.0;             ///< N m s/rad, J / dt
  std::vector<std::string> notes;  ///< warnings (e.g. the user-supplied loss differs a lot from the fit)

  /// `base` with Rs, Rr, Ls, Lr, M, J, Cf replaced (nameplate values kept).
  MotorParameters apply_to(MotorParameters base) const;
};

/// Thrown for impossible inputs or results; `field` names the offending input key.
struct IdentificationError : std::invalid_argument {
  IdentificationError(std::string field, const std::string& reason);
  std::string field;
};

/// Runs every computation of section 2.3; throws IdentificationError.
IdentificationResult identify_from_measurements(const IdentificationMeasurements& m);

}  // namespace drivebench::core
