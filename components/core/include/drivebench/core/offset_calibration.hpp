#pragma once
// Standstill current-sensor offset calibration and inverter-vector voltage
// decoding: two low-speed aids for the sensorless DTC (docs/estimators.md,
// "Low-speed sensorless DTC").
#include "drivebench/core/types.hpp"

namespace drivebench::core {

/// Current-sensor offset calibration while the inverter applies no voltage,
/// as drives do at every enable: the phase currents are then zero, so the
/// mean measured current over the window is the sensors' offset, which is
/// subtracted from every later sample. The window ends at the first sample
/// that is not idle, or after `time` seconds, and is not reopened until
/// reset(). The offset is assumed constant over a run (thermal drift is left
/// to the observers' drift loops). A sample whose current exceeds
/// `max_offset` (A, per phase) ends the window without being used: a current
/// that large is not a sensor offset (e.g. an estimator restarted while the
/// motor runs). Per phase, A; no Clarke transform involved.
struct CurrentOffsetCalibrationConfig {
  double time = 0.0;        ///< s, >= 0: calibration window (0 = off, nothing subtracted)
  double max_offset = 0.5;  ///< A, > 0: larger samples end the window unused
};

class CurrentOffsetCalibration {
 public:
  explicit CurrentOffsetCalibration(const CurrentOffsetCalibrationConfig& config = {});  ///< throws std::invalid_argument
  void reset();
  /// `idle`: the inverter applies no voltage in this sample (the caller knows,
  /// or judges it from the measured voltage). Returns i_abc minus the offset
  /// (the raw sample while the window is open).
  Abc step(const Abc& i_abc, bool idle, double dt);
  bool enabled() const { return config_.time > 0.0; }
  bool calibrating() const { return enabled() && !done_; }  ///< the window is open
  const Abc& offset() const { return offset_; }
  int samples() const { return count_; }

 private:
  CurrentOffsetCalibrationConfig config_;
  Abc sum_ = Abc::Zero();
  Abc offset_ = Abc::Zero();
  double elapsed_ = 0.0;
  int count_ = 0;
  bool done_ = false;
};

/// Stator voltage from the measured phase voltages of a two-level inverter
/// that holds one switching vector per control period (DTC): the period-mean
/// phase-to-neutral voltage is then one of the seven values
/// 2/3 Vdc e^{j (k-1) 60 deg} (k = 1..6) or 0 (amplitude-invariant Clarke).
/// The measured alpha-beta voltage is decoded to the nearest of them when it
/// lies within `tolerance` x Vdc of it, and that ideal vector, on a Vdc
/// low-passed with `vdc_tau`, replaces the measurement: the sensors' noise
/// (1 V rms per phase in the realistic scenarios) no longer enters the
/// voltage-model flux, whose integral turns it into a random-walk flux offset
/// that wobbles the flux angle at the stator frequency. A sample farther from
/// every vector (a PWM average, an inverter off with diodes conducting) is
/// passed through unchanged. Only for one-vector-per-period inverters: under
/// PWM a small mean voltage would be decoded as the zero vector.
struct VoltageVectorDecoderConfig {
  double tolerance = 0.05;  ///< (0, 0.5): accepted distance to a vector, per unit of Vdc
  double vdc_tau = 0.01;    ///< s, >= 0: low-pass of the measured Vdc (0 = none)
};

class VoltageVectorDecoder {
 public:
  explicit VoltageVectorDecoder(const VoltageVectorDecoderConfig& config = {});  ///< throws std::invalid_argument
  void reset();
  /// v_s: measured alpha-beta voltage (amplitude-invariant), V; v_dc: measured link voltage, V.
  AlphaBeta step(const AlphaBeta& v_s, double v_dc, double dt);
  bool last_decoded() const { return decoded_; }
  double filtered_vdc() const { return vdc_; }

 private:
  VoltageVectorDecoderConfig config_;
  double vdc_ = 0.0;
  bool first_ = true;
  bool decoded_ = false;
};

}  // namespace drivebench::core
