#pragma once
// Steady-state characteristic of a motor over a speed range for a given
// sinusoidal supply, from the equivalent circuit (drivebench characteristic).
#include <vector>

#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/motor_parameters.hpp"

namespace drivebench::core {

struct CharacteristicRequest {
  double v_rms = 230.0;       ///< phase voltage, V RMS
  double frequency = 50.0;    ///< Hz, > 0
  double speed_from = 0.0;    ///< mechanical rad/s
  double speed_to = 0.0;      ///< mechanical rad/s, >= speed_from
  double speed_step = 1.0;    ///< rad/s, > 0
};

struct CharacteristicResult {
  std::vector<OperatingPoint> points;  ///< speed_from, speed_from + step, ... <= speed_to (+ speed_to itself)
  double synchronous_speed = 0.0;      ///< rad/s
  double breakdown_speed = 0.0;        ///< rad/s of maximum torque
  double breakdown_torque = 0.0;       ///< N m
  double starting_torque = 0.0;        ///< N m at standstill
  double no_load_current = 0.0;        ///< A RMS at synchronous speed
};

/// Throws std::invalid_argument for a non-positive frequency or step, a
/// reversed range or more than 1e6 points.
CharacteristicResult characteristic(const MotorParameters& motor, const CharacteristicRequest& request);

}  // namespace drivebench::core
