#include "drivebench/core/offset_calibration.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace drivebench::core {

CurrentOffsetCalibration::CurrentOffsetCalibration(const CurrentOffsetCalibrationConfig& config) : config_(config) {
  if (!(std::isfinite(config.time) && config.time >= 0.0))
    throw std::invalid_argument("CurrentOffsetCalibration: time must be finite and >= 0 s (got " + std::to_string(config.time) + ")");
  if (!(std::isfinite(config.max_offset) && config.max_offset > 0.0))
    throw std::invalid_argument("CurrentOffsetCalibration: max_offset must be finite and > 0 A");
  reset();
}

void CurrentOffsetCalibration::reset() {
  sum_.setZero();
  offset_.setZero();
  elapsed_ = 0.0;
  count_ = 0;
  done_ = !enabled();
}

Abc CurrentOffsetCalibration::step(const Abc& i_abc, bool idle, double dt) {
  if (done_) return i_abc - offset_;
  const bool small = i_abc.allFinite() && i_abc.cwiseAbs().maxCoeff() <= config_.max_offset;
  if (idle && small && elapsed_ < config_.time) {
    sum_ += i_abc;
    ++count_;
    elapsed_ += dt;
    if (elapsed_ < config_.time) return i_abc;
  }
  // The window closes: at its end, or at the first sample that is not idle.
  done_ = true;
  if (count_ > 0) offset_ = sum_ / static_cast<double>(count_);
  return i_abc - offset_;
}

VoltageVectorDecoder::VoltageVectorDecoder(const VoltageVectorDecoderConfig& config) : config_(config) {
  if (!(std::isfinite(config.tolerance) && config.tolerance > 0.0 && config.tolerance < 0.5))
    throw std::invalid_argument("VoltageVectorDecoder: tolerance must lie in (0, 0.5) (per unit of Vdc)");
  if (!(std::isfinite(config.vdc_tau) && config.vdc_tau >= 0.0))
    throw std::invalid_argument("VoltageVectorDecoder: vdc_tau must be finite and >= 0 s");
  reset();
}

void VoltageVectorDecoder::reset() {
  vdc_ = 0.0;
  first_ = true;
  decoded_ = false;
}

AlphaBeta VoltageVectorDecoder::step(const AlphaBeta& v_s, double v_dc, double dt) {
  decoded_ = false;
  if (!std::isfinite(v_dc) || !v_s.allFinite()) return v_s;
  if (first_) {
    vdc_ = v_dc;
    first_ = false;
  } else if (config_.vdc_tau > 0.0) {
    vdc_ += (1.0 - std::exp(-dt / config_.vdc_tau)) * (v_dc - vdc_);
  } else {
    vdc_ = v_dc;
  }
  if (!(vdc_ > 0.0)) return v_s;
  // Nearest of the seven distinct vectors: zero, or the active vector whose
  // 60-degree sector holds v_s (magnitude 2/3 Vdc, amplitude-invariant).
  const double r = 2.0 / 3.0 * vdc_;
  const double tol = config_.tolerance * vdc_;
  if (v_s.norm() < tol) {
    decoded_ = true;
    return AlphaBeta::Zero();
  }
  const double theta = std::atan2(v_s[1], v_s[0]);
  const double k = std::round(theta / (kPi / 3.0));
  const AlphaBeta vk(r * std::cos(k * kPi / 3.0), r * std::sin(k * kPi / 3.0));
  if ((v_s - vk).norm() < tol) {
    decoded_ = true;
    return vk;
  }
  return v_s;
}

}  // namespace drivebench::core
