#include "drivebench/core/drive_inputs.hpp"

namespace drivebench::core {

EstimatorInput estimator_input(const PlantMeasurement& m, double speed_reference) {
  EstimatorInput in;
  in.i_abc = m.i_abc;
  in.v_abc = m.v_abc;
  in.v_dc = m.v_dc;
  in.speed_reference = speed_reference;
  return in;
}

ControllerInput controller_input(const PlantMeasurement& m, double speed_reference, double speed_feedback) {
  ControllerInput in;
  in.speed_reference = speed_reference;
  in.speed_feedback = speed_feedback;
  in.i_abc = m.i_abc;
  in.v_abc = m.v_abc;
  in.v_dc = m.v_dc;
  in.run = true;
  return in;
}

}  // namespace drivebench::core
