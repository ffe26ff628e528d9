#pragma once
// Steady-state accuracy map of the speed estimators on the emulated plant:
// for each (speed, load torque) point the plant runs in
// dynamometer mode (shaft speed imposed, plant truth t_load = the torque that
// holds it) fed by an open-loop V/f supply whose frequency is chosen, from
// the equivalent circuit, so that the shaft torque equals the requested load.
// Every estimator is fed the same sampled measurements (currents at t_k,
// period-mean phase voltages), exactly as drivebench-estimator would be, and
// is scored against plant truth over a window after it has settled:
//   speed error = (mean estimate - true speed) / true speed,
//   slip error  = (mean estimated slip - true slip) / true slip,
//   true slip   = (w_s - p Omega) / w_s with w_s the applied supply pulsation,
//   flux error  = (mean |psi_s estimate| - mean |psi_s true|) / mean |psi_s true|.
// Shared by the tests and `drivebench estimator-map`.
#include <string>
#include <vector>

#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/sensors.hpp"
#include "drivebench/core/speed_estimator.hpp"

namespace drivebench::core {

struct EstimatorMapConfig {
  MotorParameters motor;
  std::vector<double> speeds_rpm{400.0, 600.0, 800.0, 1000.0, 1200.0, 1400.0};
  std::vector<double> loads{0.0, 0.5, 1.0, 1.5, 2.0};  ///< shaft load torque, N m
  std::vector<EstimatorConfig::Kind> estimators{EstimatorConfig::Kind::MesogiFll, EstimatorConfig::Kind::SogiFll,
                                                EstimatorConfig::Kind::Mras};
  double dt = 1e-4;           ///< control (sampling) period, s
  int substeps = 4;           ///< plant RK4 sub-steps per period
  double vdc = 560.0;         ///< V
  double boost = 15.0;        ///< V/f boost, V peak (the V/f controller's default)
  double settle_time = 1.0;   ///< s from switch-on before the scoring window
  double window = 0.5;        ///< s, scoring window
  SensorConfig sensors;       ///< ideal by default; e.g. current offsets for the flux check
};

/// Estimator settings used by the map for one kind: MESOGI-FLL with Table 4.2
/// (k 0.8, Gamma 50), SOGI-FLL with chapter 3 (k 0.4, Gamma 40, fixed slip
/// 0.02), MRAS with its defaults; direction from the signals, no fast path.
EstimatorConfig estimator_map_settings(EstimatorConfig::Kind kind);

struct EstimatorScore {
  EstimatorConfig::Kind kind = EstimatorConfig::Kind::MesogiFll;
  double speed_rpm = 0.0;          ///< mean estimate over the window
  double slip = 0.0;               ///< mean estimated (or, for SOGI-FLL, assumed) slip
  double speed_error_pct = 0.0;    ///< of true speed (signed)
  double speed_peak_error_pct = 0.0;  ///< max |estimate - true| / true over the window
  double slip_error_pct = 0.0;     ///< of true slip (signed)
  double flux_error_pct = 0.0;     ///< mean |psi_s|, of true; 0 for estimators without flux
  double flux_peak_error_pct = 0.0;  ///< max | |psi_s est| - |psi_s true| | / mean |psi_s true| over the window
  double dc_offset = 0.0;          ///< mean estimated DC of the FLL's phase current, A (MESOGI-FLL)
  bool has_flux = false;
  bool valid = false;              ///< estimator reported valid over the whole window
};

struct EstimatorMapPoint {
  double speed_rpm = 0.0;     ///< imposed (true) speed
  double load = 0.0;          ///< requested load torque, N m
  double t_load = 0.0;        ///< plant truth load torque, mean over the window, N m
  double supply_hz = 0.0;     ///< applied stator frequency
  double supply_v = 0.0;      ///< applied phase voltage, V peak
  double slip = 0.0;          ///< true slip
  double psi_s = 0.0;         ///< true |psi_s|, mean over the window, Wb
  std::vector<EstimatorScore> scores;  ///< in the order of EstimatorMapConfig::estimators
};

/// One point; throws std::invalid_argument for a bad config and
/// std::domain_error when the load exceeds what the V/f supply can hold.
EstimatorMapPoint run_estimator_point(const EstimatorMapConfig& config, double speed_rpm, double load);
/// The whole grid, speeds outer, loads inner.
std::vector<EstimatorMapPoint> run_estimator_map(const EstimatorMapConfig& config);

const char* estimator_kind_name(EstimatorConfig::Kind kind);  ///< "mesogi", "sogi", "mras"

}  // namespace drivebench::core
