#pragma once
// Two-level three-phase voltage-source inverter feeding a star-connected
// motor with an isolated neutral: v_an = v_aN - (v_aN + v_bN + v_cN) / 3.
//
// What is applied depends on the command kind and InverterConfig::Model:
//  - Kind::Switching (any model): the switch states are held over the period;
//    phase voltages are the six-step levels 0, +-1/3, +-2/3 Vdc.
//  - Kind::Duty, Model::Averaged: leg voltage = duty x Vdc over the period.
//  - Kind::Duty, Model::CarrierPwm or Model::Switching: each leg compares its duty with a centre-aligned triangular
//    carrier (leg high for |tau - Tc/2| < d Tc/2 within each carrier period Tc,
//    carrier periods aligned to t = 0); the plant receives the EXACT average
//    of the leg voltage over every RK4 sub-step, so the PWM is resolved at
//    sub-step level.
// Non-idealities (optional): dead time td (both switches of a leg off; the
// diode chosen by the current sign conducts, so for i > 0 the rising edge is
// late by td, for i < 0 the falling edge is late by td; in the Averaged model
// this becomes the mean duty error -sign(i) td f_carrier), and a device drop
// Vd per conducting device (leg voltage - Vd sign(i)).
// The current sign is sampled at the start of each sub-step.
#include <array>

#include "drivebench/core/plant.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

class Inverter {
 public:
  /// Throws std::invalid_argument for a non-positive Vdc or carrier frequency, negative dead time or drop.
  explicit Inverter(const InverterConfig& config);
  void reset();
  const InverterConfig& config() const { return c_; }

  /// True when the command can be applied: duties finite and within [0, 1]
  /// (Kind::Duty), switch states 0 or 1 (Kind::Switching), a known kind.
  static bool valid(const InverterCommand& cmd);

  /// Latches a (valid) command for the control period starting at t_start (s).
  void latch(const InverterCommand& cmd, double t_start);
  /// Mean phase-to-neutral voltages over the sub-step [t, t + h] with the
  /// phase currents i_abc at its start (used for dead time and drops).
  Abc phase_voltages(double t, double h, const Abc& i_abc) const;
  /// Leg voltage (to the DC- rail) with both switches of the leg off, set by
  /// the anti-parallel diode that carries the phase current of sign s: s > 0
  /// (out of the leg into the motor) lower diode, 0 - Vd; s < 0 upper diode,
  /// Vdc + Vd. A leg whose current is zero blocks and has no imposed voltage.
  double diode_leg_voltage(int s) const { return s > 0 ? -c_.device_drop : c_.vdc + c_.device_drop; }
  /// Leg high-side duty as latched (0/1 in the Switching model).
  const Abc& leg_duty() const { return duty_; }

 private:
  double high_time(int leg, double t, double h, double i) const;
  InverterConfig c_;
  Abc duty_ = Abc::Constant(0.5);
  Abc previous_ = Abc::Zero();  // leg state before the latch (Switching model dead time)
  double t_start_ = 0.0;
  bool switching_states_ = false;
};

/// Sinusoidal PWM duties for phase-voltage references v_abc (V): d = 1/2 + v / Vdc,
/// clamped to [0, 1]; linear up to Vdc/2 peak.
Abc sine_pwm_duty(const Abc& v_abc, double vdc);
/// Space-vector PWM by min-max zero-sequence injection: d = 1/2 + (v - (max + min)/2) / Vdc,
/// clamped to [0, 1]; linear up to Vdc/sqrt(3) peak.
Abc svpwm_duty(const Abc& v_abc, double vdc);

}  // namespace drivebench::core
