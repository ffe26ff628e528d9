#include "drivebench/core/pwm_modulator.hpp"

#include <algorithm>

namespace drivebench::core {

Abc modulate(const Abc& v_abc, double v_dc, PwmMode mode) {
  double v0 = 0.0;
  if (mode == PwmMode::SpaceVector) v0 = -0.5 * (v_abc.maxCoeff() + v_abc.minCoeff());
  Abc d;
  const double inv = v_dc > 0.0 ? 1.0 / v_dc : 0.0;
  for (int k = 0; k < 3; ++k) d[k] = std::clamp(0.5 + (v_abc[k] + v0) * inv, 0.0, 1.0);
  return d;
}

double linear_voltage_limit(double v_dc, PwmMode mode) {
  return mode == PwmMode::SpaceVector ? v_dc / kSqrt3 : 0.5 * v_dc;
}

Abc phase_voltages_from_duty(const Abc& duty, double v_dc) {
  const Abc leg = duty * v_dc;
  return leg.array() - leg.mean();
}

}  // namespace drivebench::core
