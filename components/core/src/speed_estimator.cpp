#include "drivebench/core/speed_estimator.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "drivebench/core/rotation_direction.hpp"
#include "drivebench/core/sogi.hpp"

namespace drivebench::core {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("EstimatorConfig: " + what);
}

void validate_common(const EstimatorConfig& c, const MotorParameters& motor) {
  const auto motor_errors = validate(motor);
  require(motor_errors.empty(), motor_errors.empty() ? std::string{} : "motor: " + motor_errors.front());
  require(c.phase >= 0 && c.phase <= 2, "phase must be 0, 1 or 2 (got " + std::to_string(c.phase) + ")");
  require(std::isfinite(c.fixed_slip) && c.fixed_slip >= 0.0 && c.fixed_slip < 1.0, "fixed_slip must lie in [0, 1)");
}

SogiFllConfig sogi_fll_config(const EstimatorConfig& c) {
  SogiFllConfig s;
  s.k = c.k;
  s.gamma = c.gamma;
  s.f_min = c.f_min;
  s.f_max = c.f_max;
  s.f_init = c.f_init;
  s.min_amplitude = c.min_amplitude;
  return s;
}

bool finite(const Abc& x) { return x.allFinite(); }

/// Chapter 3 estimator: SOGI-FLL on one phase current, fixed-slip speed law
/// (thesis eq. 3.11, N = (1 - s) 60 f_s / p, i.e. omega_m = (1 - s) omega_s / p).
class SogiFllSpeedEstimator final : public SpeedEstimator {
 public:
  SogiFllSpeedEstimator(const EstimatorConfig& config, const MotorParameters& motor)
      : config_(config), pole_pairs_(motor.pole_pairs), fll_(sogi_fll_config(config)) {
    // The FLL settles in about 4/Gamma (linearised loop dw/dt = -Gamma (w - w_in)).
    settle_time_ = config.gamma > 0.0 ? 4.0 / config.gamma : 0.0;
    reset();
  }

  void reset() override {
    fll_.reset();
    direction_.reset();
    ungated_time_ = 0.0;
    rejected_ = 0;
    out_ = {};
    out_.frequency = config_.f_init;
    out_.slip = config_.fixed_slip;
  }

  EstimatorOutput step(const EstimatorInput& in, double dt) override {
    const bool need_others = config_.direction == EstimatorConfig::Direction::FromSignals;
    const double v = in.i_abc[config_.phase];
    if (!std::isfinite(v) || (need_others && !finite(in.i_abc)) || !std::isfinite(dt) || !(dt > 0.0) ||
        (!need_others && !std::isfinite(in.speed_reference))) {
      ++rejected_;
      // Let the FLL know the time passed so it integrates over the gap.
      fll_.step(std::numeric_limits<double>::quiet_NaN(), dt);
      out_.rejected_samples = rejected_;
      return out_;
    }
    const SogiFllOutput f = fll_.step(v, dt);
    ungated_time_ = f.gated ? 0.0 : ungated_time_ + dt;

    int dir = out_.direction;
    if (need_others) {
      dir = direction_.step(in.i_abc, config_.phase, f.beta, f.amplitude, config_.min_amplitude, dt);
    } else if (in.speed_reference != 0.0) {
      dir = in.speed_reference > 0.0 ? 1 : -1;  // thesis: sign of the speed reference
    }

    out_.frequency = f.frequency;
    out_.omega_s = dir * f.omega;
    out_.slip = config_.fixed_slip;
    out_.omega_m = (1.0 - config_.fixed_slip) * out_.omega_s / pole_pairs_;
    out_.i_filtered = {f.alpha, f.beta};
    out_.dc_offset = 0.0;
    out_.theta = f.theta;
    out_.direction = dir;
    out_.valid = !f.gated && ungated_time_ >= settle_time_;
    out_.rejected_samples = rejected_;
    return out_;
  }

 private:
  EstimatorConfig config_;
  int pole_pairs_;
  SogiFll fll_;
  RotationDirection direction_;
  double settle_time_ = 0.0;
  double ungated_time_ = 0.0;
  std::uint32_t rejected_ = 0;
  EstimatorOutput out_{};
};

}  // namespace

std::unique_ptr<SpeedEstimator> make_speed_estimator(const EstimatorConfig& config, const MotorParameters& motor) {
  validate_common(config, motor);
  switch (config.kind) {
    case EstimatorConfig::Kind::SogiFll:
      return std::make_unique<SogiFllSpeedEstimator>(config, motor);
    case EstimatorConfig::Kind::MesogiFll:
    case EstimatorConfig::Kind::Mras:
      break;
  }
  throw std::invalid_argument("EstimatorConfig: estimator kind " + std::to_string(static_cast<int>(config.kind)) +
                              " is not implemented");
}

}  // namespace drivebench::core
