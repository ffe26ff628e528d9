#pragma once
// Drive control strategies behind one interface, selected by config.
#include <cstdint>
#include <memory>

#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct ControllerInput {
  double speed_reference = 0.0;  ///< mech rad/s
  double speed_feedback = 0.0;   ///< mech rad/s: encoder or estimate, chosen by the caller
  Abc i_abc = Abc::Zero();       ///< A
  Abc v_abc = Abc::Zero();       ///< V
  double v_dc = 560.0;           ///< V
  bool run = true;               ///< false: inverter disabled, internal state held at rest
};

struct ControllerOutput {
  InverterCommand command;
  double omega_s = 0.0;            ///< commanded stator electrical pulsation, rad/s
  double slip_pulsation = 0.0;     ///< commanded slip pulsation, rad/s
  double voltage_amplitude = 0.0;  ///< commanded phase voltage peak, V
  double torque_reference = 0.0;   ///< N m (DTC/FOC)
  double flux_reference = 0.0;     ///< Wb
};

struct VfConfig {
  double kp = 0.0;               ///< PI on speed error (mech rad/s) -> slip pulsation (rad/s); defaults set in the .cpp doc
  double ki = 0.0;
  double max_slip_pulsation = 0.0;  ///< rad/s; 0 = derived from the motor
  double boost_voltage = 0.0;    ///< V peak at zero frequency (Rs drop compensation)
  double max_voltage = 0.0;      ///< V peak; 0 = linear SVPWM limit Vdc/sqrt(3)
  bool space_vector = true;      ///< min-max zero-sequence injection (SVPWM) or plain sine PWM
};

struct ControllerConfig {
  enum class Kind : std::uint8_t { Vf = 0, Dtc = 1, Foc = 2 };
  Kind kind = Kind::Vf;
  VfConfig vf;
  double max_current = 5.0;      ///< A peak, current limit used by the strategy
};

class DriveController {
 public:
  virtual ~DriveController() = default;
  virtual void reset() = 0;
  virtual ControllerOutput step(const ControllerInput& in, double dt) = 0;
};

/// throws std::invalid_argument for an invalid config
std::unique_ptr<DriveController> make_drive_controller(const ControllerConfig& config, const MotorParameters& motor);

}  // namespace drivebench::core
