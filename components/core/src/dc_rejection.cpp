#include "drivebench/core/dc_rejection.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

DcRejection::DcRejection(const DcRejectionConfig& config)
    : config_(config), alpha_axis_(config.k), beta_axis_(config.k) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(config.k) || !positive(config.ratio) || !positive(config.omega_f_max))
    throw std::invalid_argument("DcRejection: k, ratio and omega_f_max must be finite and > 0");
  if (!std::isfinite(config.min_rotation) || config.min_rotation < 0.0)
    throw std::invalid_argument("DcRejection: min_rotation must be finite and >= 0");
}

void DcRejection::reset() {
  alpha_axis_.reset();
  beta_axis_.reset();
  dc_.setZero();
}

DcRejectionOutput DcRejection::step(const DcRejectionInput& in, double dt) {
  DcRejectionOutput o;
  const double w = std::abs(in.omega);
  // The notch runs on every sample so that its state is settled when the
  // estimate is released; only the LPF is held.
  const auto c = alpha_axis_.coefficients(std::max(w, config_.min_rotation > 0.0 ? config_.min_rotation : 1.0), dt);
  const double na = in.x[0] - alpha_axis_.step(in.x[0], c)[0];
  const double nb = in.x[1] - beta_axis_.step(in.x[1], c)[0];
  if (in.adapt && w >= config_.min_rotation && w > 0.0) {
    const double wf = std::min(config_.omega_f_max, config_.ratio * w);
    const double a = 1.0 - std::exp(-wf * dt);
    dc_ += a * (AlphaBeta(na, nb) - dc_);
    o.adapting = true;
  }
  o.dc = dc_;
  o.ac = in.x - dc_;
  return o;
}

}  // namespace drivebench::core
