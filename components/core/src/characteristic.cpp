#include "drivebench/core/characteristic.hpp"

#include <cmath>
#include <stdexcept>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

CharacteristicResult characteristic(const MotorParameters& motor, const CharacteristicRequest& r) {
  if (!(r.frequency > 0.0) || !std::isfinite(r.frequency))
    throw std::invalid_argument("characteristic: supply frequency must be > 0 Hz");
  if (!(r.v_rms >= 0.0) || !std::isfinite(r.v_rms)) throw std::invalid_argument("characteristic: supply voltage must be >= 0 V");
  if (!(r.speed_step > 0.0) || !std::isfinite(r.speed_step))
    throw std::invalid_argument("characteristic: speed step must be > 0");
  if (!std::isfinite(r.speed_from) || !std::isfinite(r.speed_to) || r.speed_to < r.speed_from)
    throw std::invalid_argument("characteristic: speed range must be finite with from <= to");
  const double span = (r.speed_to - r.speed_from) / r.speed_step;
  if (span > 1e6) throw std::invalid_argument("characteristic: more than 1e6 speed points");
  const EquivalentCircuit ec(motor);  // validates the motor
  CharacteristicResult out;
  // Index-based grid (no accumulated rounding); the end point is included
  // when the range is not a whole number of steps.
  const long n = static_cast<long>(std::floor(span + 1e-9));
  out.points.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) out.points.push_back(ec.at_speed(r.v_rms, r.frequency, r.speed_from + static_cast<double>(k) * r.speed_step));
  const double last = r.speed_from + static_cast<double>(n) * r.speed_step;
  if (r.speed_to - last > 1e-9 * std::max(1.0, std::fabs(r.speed_to)))
    out.points.push_back(ec.at_speed(r.v_rms, r.frequency, r.speed_to));
  out.synchronous_speed = kTwoPi * r.frequency / motor.pole_pairs;
  out.breakdown_speed = ec.breakdown_speed(r.v_rms, r.frequency);
  out.breakdown_torque = ec.at_speed(r.v_rms, r.frequency, out.breakdown_speed).torque;
  out.starting_torque = ec.at_speed(r.v_rms, r.frequency, 0.0).torque;
  out.no_load_current = ec.at_speed(r.v_rms, r.frequency, out.synchronous_speed).current_rms;
  return out;
}

}  // namespace drivebench::core
