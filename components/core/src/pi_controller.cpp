#include "drivebench/core/pi_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

namespace {
void check(const PiConfig& c) {
  if (!std::isfinite(c.kp) || !std::isfinite(c.ki) || c.kp < 0.0 || c.ki < 0.0)
    throw std::invalid_argument("PiController: kp and ki must be finite and >= 0");
  if (std::isnan(c.out_min) || std::isnan(c.out_max) || !(c.out_min <= c.out_max))
    throw std::invalid_argument("PiController: out_min must be <= out_max");
  if (!std::isfinite(c.back_calculation_gain) || c.back_calculation_gain < 0.0)
    throw std::invalid_argument("PiController: back_calculation_gain must be finite and >= 0");
}
}  // namespace

PiController::PiController(const PiConfig& config) : config_(config) { check(config_); }

void PiController::reset(double integral) {
  integral_ = std::clamp(integral, config_.out_min, config_.out_max);
  output_ = integral_;
  saturated_ = false;
}

void PiController::set_limits(double out_min, double out_max) {
  if (std::isnan(out_min) || std::isnan(out_max) || !(out_min <= out_max))
    throw std::invalid_argument("PiController::set_limits: out_min must be <= out_max");
  config_.out_min = out_min;
  config_.out_max = out_max;
}

double PiController::step(double error, double dt) {
  const double u = config_.kp * error + integral_;
  const double u_sat = std::clamp(u, config_.out_min, config_.out_max);
  saturated_ = (u_sat != u);
  if (config_.back_calculation_gain > 0.0) {
    integral_ += dt * (config_.ki * error + config_.back_calculation_gain * (u_sat - u));
  } else {
    // Conditional integration: hold the state while saturated and the error
    // would drive the output further into the limit.
    const bool pushing_out = (u > config_.out_max && error > 0.0) || (u < config_.out_min && error < 0.0);
    if (!pushing_out) integral_ += dt * config_.ki * error;
    integral_ = std::clamp(integral_, config_.out_min, config_.out_max);
  }
  output_ = u_sat;
  return u_sat;
}

void PiController::set_gains(double kp, double ki) {
  if (!(kp >= 0.0) || !std::isfinite(kp) || !(ki >= 0.0) || !std::isfinite(ki))
    throw std::invalid_argument("PI gains must be finite and >= 0");
  config_.kp = kp;
  config_.ki = ki;
}

void PiController::set_gain(const std::string& name, const std::string& kp_name, double value) {
  if (name == kp_name) set_gains(value, config_.ki);
  else set_gains(config_.kp, value);
}

void PiController::transfer_feedback(double from, double to, double feedforward) {
  // u = kp (r - fb) + I + ff fb: the jump (to - from) in fb is made up in I.
  reset(integral_ + (config_.kp - feedforward) * (to - from));
}

}  // namespace drivebench::core
