#include "drivebench/core/rotation_direction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

RotationDirection::RotationDirection(const RotationDirectionConfig& config) : config_(config) {
  if (!(config.tau > 0.0) || !std::isfinite(config.tau))
    throw std::invalid_argument("RotationDirectionConfig: tau must be finite and > 0");
  if (!(config.threshold > 0.0 && config.threshold < 1.0))
    throw std::invalid_argument("RotationDirectionConfig: threshold must lie in (0, 1)");
  if (config.initial != 1 && config.initial != -1)
    throw std::invalid_argument("RotationDirectionConfig: initial must be +1 or -1");
  reset();
}

void RotationDirection::reset() {
  indicator_ = 0.0;
  direction_ = config_.initial;
}

int RotationDirection::step(const Abc& i_abc, int phase, double beta, double amplitude, double min_amplitude,
                            double dt) {
  if (!(amplitude > min_amplitude) || !(amplitude > 0.0)) return direction_;
  const int next = (phase + 1) % 3, prev = (phase + 2) % 3;
  const double q = 2.0 * (i_abc[next] - i_abc[prev]) * beta / (kSqrt3 * amplitude * amplitude);
  // Clamp the raw sample so a single outlier cannot drive the filter far.
  const double a = std::min(dt / config_.tau, 1.0);
  indicator_ += a * (std::clamp(q, -3.0, 3.0) - indicator_);
  if (indicator_ > config_.threshold) direction_ = 1;
  else if (indicator_ < -config_.threshold) direction_ = -1;
  return direction_;
}

}  // namespace drivebench::core
