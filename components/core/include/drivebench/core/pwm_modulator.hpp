#pragma once
// Duty cycles of a two-level inverter from phase voltage references.
//
// Leg voltage (to the negative rail) = d * Vdc; the phase-to-neutral voltage
// of a star load is the leg voltage minus the mean of the three legs, so any
// common (zero-sequence) term added to the three duties is invisible to the
// motor. Sine PWM: d = 0.5 + v / Vdc (linear up to Vdc/2 peak). SVPWM
// equivalent: add the min-max zero sequence v0 = -(max(v) + min(v)) / 2
// (linear up to Vdc/sqrt(3) peak, identical to symmetric space-vector PWM).
// Duties are always clipped to [0, 1] (over-modulation clips the peaks).
#include "drivebench/core/types.hpp"

namespace drivebench::core {

enum class PwmMode { Sine, SpaceVector };

/// Duty cycles for phase-to-neutral references `v_abc` (V) on a link of `v_dc` (V, > 0).
Abc modulate(const Abc& v_abc, double v_dc, PwmMode mode);

/// Largest phase peak the mode reproduces without clipping (Vdc/2 or Vdc/sqrt(3)).
double linear_voltage_limit(double v_dc, PwmMode mode);

/// Average phase-to-neutral voltages that duties `duty` produce on a link `v_dc`.
Abc phase_voltages_from_duty(const Abc& duty, double v_dc);

}  // namespace drivebench::core
