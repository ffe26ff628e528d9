#pragma once
// Discrete PI regulator with output limits and anti-windup, used by every
// speed and current loop of the drive controllers.
//
// Discretisation: forward (explicit) Euler on the integral state,
//   u_k = kp e_k + I_k,        I_{k+1} = I_k + dt (ki e_k + kaw (sat(u_k) - u_k)).
// Anti-windup: with back_calculation_gain (kaw, 1/s) > 0 the integrator is
// bled by the saturation excess (back-calculation); with kaw = 0 it is
// clamped instead (conditional integration: no integration while the output
// is saturated and the error pushes it further out; the state itself never
// leaves [out_min, out_max]).
#include <limits>
#include <string>

namespace drivebench::core {

struct PiConfig {
  double kp = 0.0;  ///< proportional gain (output units per error unit)
  double ki = 0.0;  ///< integral gain (output units per error unit per s)
  double out_min = -std::numeric_limits<double>::infinity();
  double out_max = std::numeric_limits<double>::infinity();
  double back_calculation_gain = 0.0;  ///< 1/s; 0 = clamping anti-windup
};

class PiController {
 public:
  PiController() = default;
  explicit PiController(const PiConfig& config);  ///< throws std::invalid_argument for an invalid config

  /// Clears the integral (or presets it, for bumpless transfer).
  void reset(double integral = 0.0);
  /// One control period: returns the saturated output for error `e`.
  double step(double error, double dt);
  /// Changes the limits at run time (e.g. speed-dependent torque/slip limits).
  void set_limits(double out_min, double out_max);
  /// Changes the gains at run time (operator tuning); the integral state is
  /// kept, so the output does not jump by more than the proportional change.
  /// Throws std::invalid_argument for a negative or non-finite gain.
  void set_gains(double kp, double ki);
  /// Operator tuning by name: `kp_name` sets kp, any other name ki (set_gains' checks).
  void set_gain(const std::string& name, const std::string& kp_name, double value);
  /// Bumpless feedback transfer: the error is reference - feedback, and the
  /// feedback jumps from `from` to `to` between two steps. Presets the integral
  /// so that output + feedforward x feedback does not jump (feedforward: a
  /// term the caller adds on the feedback, e.g. V/f's p omega_m; 0 if none).
  void transfer_feedback(double from, double to, double feedforward = 0.0);

  double integral() const { return integral_; }
  double output() const { return output_; }
  bool saturated() const { return saturated_; }
  const PiConfig& config() const { return config_; }

 private:
  PiConfig config_;
  double integral_ = 0.0;
  double output_ = 0.0;
  bool saturated_ = false;
};

}  // namespace drivebench::core
