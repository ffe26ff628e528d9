#pragma once
// DC rejection for a rotating alpha-beta signal (current-sensor offsets on the
// sensorless estimator's input).
//
// A 0.5 % current-sensor offset (0.1 A of a 20 A full scale) is a constant
// vector added to the measured i_s. Through the voltage model it becomes a
// constant emf error Rs i_dc, whose integral is a flux offset that turns the
// estimated flux circle off-centre: its angle then wobbles at the stator
// frequency, and so does every speed derived from it (the rotor-flux fast path
// rippled +-25 % with 0.1 A). The DC part of i_s also enters sigma Ls i_s and
// the torque cross(psi_s, i_s) directly.
//
// Per axis, the DC is the low-passed output of a SOGI notch tuned to the
// stator pulsation w: dc = LPF_wf(x - SOGI_alpha(x)). The notch has zero gain
// at w and unit gain at DC, so in steady state dc is exactly the offset, with
// no leakage of the fundamental (unlike a plain low-pass). The cut-off
// wf = min(omega_f_max, ratio |w|) keeps the notch's neighbourhood (and the
// 2w, 5w ... harmonics) well attenuated at low stator frequency. Offsets are
// constant, so the estimate may be slow.
// The estimate is frozen (held, still subtracted) while |w| < min_rotation or
// while the caller says the tuning is not trustworthy (`adapt` false, e.g. an
// FLL that has not locked): at standstill magnetisation the current is DC on
// purpose and must not be learnt as an offset.
// Discretisation: pre-warped Tustin SOGI (sogi.hpp), exact first-order step
// for the LPF.
#include "drivebench/core/sogi.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct DcRejectionConfig {
  double k = 1.0;                        ///< SOGI damping of the notch (> 0)
  double ratio = 0.1;                    ///< wf / |w| (> 0)
  double omega_f_max = kTwoPi * 2.0;     ///< rad/s, cap of wf (> 0)
  double min_rotation = kTwoPi * 2.0;    ///< rad/s, below |w| the estimate is held (>= 0)
};

struct DcRejectionInput {
  AlphaBeta x = AlphaBeta::Zero();  ///< signal with an unknown constant offset
  double omega = 0.0;               ///< its rotation pulsation, rad/s (sign ignored)
  bool adapt = true;                ///< false: hold the offset estimate
};

struct DcRejectionOutput {
  AlphaBeta ac = AlphaBeta::Zero();  ///< x minus the estimated offset
  AlphaBeta dc = AlphaBeta::Zero();  ///< estimated offset
  bool adapting = false;             ///< the estimate moved this step
};

class DcRejection {
 public:
  explicit DcRejection(const DcRejectionConfig& config = {});  ///< throws std::invalid_argument
  void reset();
  DcRejectionOutput step(const DcRejectionInput& in, double dt);
  const AlphaBeta& dc() const { return dc_; }
  const DcRejectionConfig& config() const { return config_; }

 private:
  DcRejectionConfig config_;
  Sogi alpha_axis_, beta_axis_;
  AlphaBeta dc_ = AlphaBeta::Zero();
};

}  // namespace drivebench::core
