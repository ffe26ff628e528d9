#include "drivebench/core/powder_brake.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drivebench::core {

PowderBrake::PowderBrake(double max_torque, double time_constant)
    : max_torque_(max_torque), time_constant_(time_constant) {
  if (!(max_torque >= 0.0) || !std::isfinite(max_torque))
    throw std::invalid_argument("PowderBrake: max_torque must be finite and >= 0 (got " + std::to_string(max_torque) + ")");
  if (!(time_constant >= 0.0) || !std::isfinite(time_constant))
    throw std::invalid_argument("PowderBrake: time_constant must be finite and >= 0 (got " +
                                std::to_string(time_constant) + ")");
}

void PowderBrake::update(double demand, double h) {
  const double target = std::isfinite(demand) ? std::min(std::fabs(demand), max_torque_) : 0.0;
  if (time_constant_ <= 0.0) {
    magnitude_ = target;
    return;
  }
  if (h != cached_h_) {  // the sub-step is constant in a run: one exp per run, not per sub-step
    cached_h_ = h;
    cached_gain_ = 1.0 - std::exp(-h / time_constant_);
  }
  magnitude_ += cached_gain_ * (target - magnitude_);
}

double PowderBrake::torque(double omega, double drive_torque) const {
  if (omega > 0.0) return magnitude_;
  if (omega < 0.0) return -magnitude_;
  return std::clamp(drive_torque, -magnitude_, magnitude_);
}

bool PowderBrake::holds(double omega, double drive_torque) const {
  return omega == 0.0 && std::fabs(drive_torque) <= magnitude_;
}

}  // namespace drivebench::core
