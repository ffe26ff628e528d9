#include "drivebench/core/operator_reference.hpp"

#include <cmath>
#include <stdexcept>

namespace drivebench::core {

void OperatorSpeedReference::set_speed(double speed) {
  if (!std::isfinite(speed)) throw std::invalid_argument("operator speed reference must be finite");
  target_ = speed;
  ramp_ = next_ramp_;
  active_ = true;
}

void OperatorSpeedReference::set_ramp(double rate) {
  if (!std::isfinite(rate) || rate < 0.0) throw std::invalid_argument("operator ramp rate must be finite and >= 0");
  next_ramp_ = rate;
}

double OperatorSpeedReference::step(double scenario, double dt) {
  if (active_) {
    // From the reference in force, not the profile's value: no jump when the operator takes over.
    const double diff = target_ - in_force_;
    const double max_change = ramp_ * dt;
    in_force_ = ramp_ <= 0.0 || std::fabs(diff) <= max_change ? target_ : in_force_ + std::copysign(max_change, diff);
  } else {
    in_force_ = scenario;
  }
  return in_force_;
}

}  // namespace drivebench::core
