#include "drivebench/core/drive_controller.hpp"

#include <cmath>

#include <stdexcept>

#include "drivebench/core/dtc.hpp"
#include "drivebench/core/foc.hpp"
#include "drivebench/core/vf_controller.hpp"

namespace drivebench::core {

std::unique_ptr<DriveController> make_drive_controller(const ControllerConfig& config, const MotorParameters& motor) {
  switch (config.kind) {
    case ControllerConfig::Kind::Vf:
      return std::make_unique<VfController>(config, motor);
    case ControllerConfig::Kind::Dtc:
      return std::make_unique<DtcController>(config, motor);
    case ControllerConfig::Kind::Foc:
      return std::make_unique<FocController>(config, motor);
  }
  throw std::invalid_argument("make_drive_controller: unknown controller kind");
}

std::optional<std::string> check_tunable(const std::string& name, double value, double min, bool strict) {
  if (!std::isfinite(value)) return name + " must be a finite number";
  if (strict ? !(value > min) : !(value >= min))
    return name + " must be " + (strict ? "> " : ">= ") + std::to_string(min) + " (got " + std::to_string(value) + ")";
  return std::nullopt;
}

void require_tunable(const std::string& name, double value, double min, bool strict) {
  if (auto why = check_tunable(name, value, min, strict)) throw std::invalid_argument(*why);
}

void require_in_range(const std::string& name, double value, double min, double max) {
  if (!(std::isfinite(value) && value > min && value <= max))
    throw std::invalid_argument(name + " must be in (" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(value) + ")");
}

ParameterResult DriveController::with_value_in_force(ParameterResult r, const std::string& name) const {
  for (const auto& [n, v] : parameters())
    if (n == name) r.value = v;
  return r;
}

ParameterResult DriveController::set_parameter(const std::string& name, double value) {
  ParameterResult r;
  std::string known;
  for (const auto& [n, v] : parameters()) {
    known += (known.empty() ? "" : ", ") + n;
    if (n == name) r.value = v;
  }
  r.reason = "unknown parameter '" + name + "' (tunable: " + (known.empty() ? std::string("none") : known) + ")";
  (void)value;
  return r;
}

}  // namespace drivebench::core
