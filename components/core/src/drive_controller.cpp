#include "drivebench/core/drive_controller.hpp"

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

}  // namespace drivebench::core
