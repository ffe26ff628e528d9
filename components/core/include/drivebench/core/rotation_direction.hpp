#pragma once
// Direction of rotation from the phase sequence of the three currents.
//
// The SOGI on phase x gives beta = I sin(theta) for i_x = I cos(theta), with
// theta always increasing (the FLL frequency is unsigned). For a positive
// (a-b-c) sequence the next phase lags by 120 deg and the previous one leads,
// so (i_next - i_prev) = +sqrt(3) I sin(theta) = +sqrt(3) beta; for a negative
// sequence the sign flips. The normalised product
//   q = 2 (i_next - i_prev) beta / (sqrt(3) |i_ab|^2)
// has mean +1 (forward) or -1 (reverse) and a 2 theta ripple; it is low-passed
// (first order, forward Euler, time constant tau) and compared with a
// hysteresis threshold, so noise near zero current never flips the direction.
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct RotationDirectionConfig {
  double tau = 0.02;        ///< s, low-pass time constant of the sequence indicator
  double threshold = 0.3;   ///< |filtered indicator| needed to change direction (0..1)
  int initial = 1;          ///< direction after reset (+1 / -1)
};

class RotationDirection {
 public:
  explicit RotationDirection(const RotationDirectionConfig& config = {});
  void reset();
  /// i_abc: measured phase currents; phase: index of the SOGI phase; beta, amplitude: SOGI outputs.
  /// Holds the last direction while amplitude <= min_amplitude.
  int step(const Abc& i_abc, int phase, double beta, double amplitude, double min_amplitude, double dt);
  int direction() const { return direction_; }
  double indicator() const { return indicator_; }  ///< filtered sequence indicator, about +1 / -1

 private:
  RotationDirectionConfig config_;
  double indicator_ = 0.0;
  int direction_ = 1;
};

}  // namespace drivebench::core
