#pragma once
// Stator flux by the voltage model psi_s = integral(v_s - Rs i_s) (thesis eq. 4.9)
// and torque Te = 3/2 p cross(psi_s, i_s) (eq. 4.13, amplitude-invariant Clarke).
//
// Drift-free integrator: an ESOGI per axis tuned to the (unsigned) stator
// pulsation w. The ESOGI quadrature output of a sinusoid E cos(w t) is
// E sin(w t), which is exactly w times its integral, so psi_x = beta_x / w.
// Because the ESOGI beta has zero DC gain (see esogi.hpp), a DC offset in the
// measured current or voltage gives no flux offset and no drift, and there is
// no magnitude/phase error at the fundamental (unlike a plain low-pass
// "integrator", which needs a compensation). It holds for either direction of
// rotation since each axis is integrated separately. The price: harmonics of
// e are attenuated (band-pass), and the estimate follows frequency changes
// with the SOGI dynamics (time constant about 2/(k w)).
//
// Sample alignment: the plant's voltage sensors report the mean phase voltage
// over the period just ended, i.e. the voltage at t_k - dt/2, while the
// currents are sampled at t_k. Mixing the two puts psi_s half a sample
// (w dt / 2, 0.9 deg at 50 Hz and 10 kHz) behind i_s; on the thesis motor that
// reads as a torque error of ~0.06 N m at 50 Hz (slip +0.09 %, 60 % of the
// no-load slip; see the estimator map in README). With voltage_period_mean the
// emf uses the current at the same instant, (i[k] + i[k-1]) / 2, and the flux
// of each axis is advanced by half a sample, psi_x(t_k) =
// (beta_x cos d + alpha_x sin d) / w with d = w dt / 2 (exact for the
// fundamental, direction-free since each axis is a real sinusoid).
#include "drivebench/core/dc_rejection.hpp"
#include "drivebench/core/esogi.hpp"
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct StatorFluxEstimatorConfig {
  double Rs = 12.5;                  ///< ohm
  int pole_pairs = 2;
  double k = 1.0;                    ///< gain of the integrating ESOGIs
  double omega_f = kTwoPi * 30.0;    ///< rad/s, their DC-estimator cut-off
  double omega_min = kTwoPi * 0.5;   ///< rad/s, floor of the pulsation used (1/w)
  /// >= 0 (0 = off): the ESOGIs' DC cut-off is min(omega_f, omega_f_ratio x w),
  /// as MesogiFllConfig::omega_f_ratio (the same phase argument at low w).
  double omega_f_ratio = 0.0;
  /// true: v_s is the mean over the period ending at the current sample (the plant's ideal sensors)
  bool voltage_period_mean = true;
};

struct StatorFluxOutput {
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< Wb (amplitude-invariant: |psi_s| = phase peak flux linkage)
  double magnitude = 0.0;                ///< |psi_s|, Wb
  double te = 0.0;                       ///< N m, 3/2 p cross(psi_s, i_s)
  AlphaBeta emf = AlphaBeta::Zero();     ///< v_s - Rs i_s, V
};

class StatorFluxEstimator {
 public:
  explicit StatorFluxEstimator(const StatorFluxEstimatorConfig& config);
  StatorFluxEstimator(const MotorParameters& motor, double k, double omega_f);
  void reset();
  /// v_s, i_s: amplitude-invariant alpha-beta voltage and current; omega: |stator pulsation|, rad/s.
  StatorFluxOutput step(const AlphaBeta& v_s, const AlphaBeta& i_s, double omega, double dt);
  const StatorFluxEstimatorConfig& config() const { return config_; }

 private:
  StatorFluxEstimatorConfig config_;
  Esogi alpha_axis_, beta_axis_;
  AlphaBeta i_prev_ = AlphaBeta::Zero();
  bool first_ = true;
};

}  // namespace drivebench::core

namespace drivebench::core {

/// DTC's flux observer (dtc.hpp uses it; here beside the other voltage-model fluxes).
/// Voltage-model stator flux psi_s = integral(v_s - Rs i_s) (eq. 4.9).
/// Discretisation: forward Euler with the voltage applied over the last
/// period (exact for piecewise-constant switching states) and the Rs drop by
/// the trapezoid rule on the currents at both ends of the period.
/// Drift-free form: a rotating flux has no true mean, so the mean m of the
/// estimate (low-pass 3a) is driven to zero by a PI correction
///   psi' = v - Rs i - (a m + a^2/3 integral(m)),   m' = 3a (psi - m),
/// whose three poles sit at -a; the integral part cancels a constant
/// voltage/current-sensor offset exactly (a pure integrator would drift).
/// a = min(offset_bandwidth, offset_ratio |omega_s|), with omega_s low-passed
/// at 50 rad/s, and the loop runs only while that rotation exceeds
/// min_rotation (at standstill magnetisation the flux is DC on purpose, and a
/// slow flux would be distorted).
/// The mean is a plain low-pass of the rotating flux, so 3a must stay well
/// below |omega_s| (ratio 0.1: a rotating residual of 30 %). With offset_notch
/// the flux first passes a SOGI notch (k = 1) at the rotation, which takes the
/// fundamental out of the mean, so that a larger ratio can be used: a flux DC
/// left by a transient then decays faster at low speed.
struct StatorFluxObserverConfig {
  double offset_bandwidth = 5.0;        ///< rad/s, cap of a (0 = pure integrator), >= 0
  double offset_ratio = 0.1;            ///< a / |omega_s|, (0, 0.5]
  bool offset_notch = false;            ///< notch the rotation out of the mean
  double min_rotation = kTwoPi * 2.0;   ///< rad/s, >= 0: below it the loop holds
};

class StatorFluxObserver {
 public:
  StatorFluxObserver() = default;
  StatorFluxObserver(double rs, double offset_bandwidth)
      : StatorFluxObserver(rs, StatorFluxObserverConfig{.offset_bandwidth = offset_bandwidth}) {}
  StatorFluxObserver(double rs, const StatorFluxObserverConfig& config)
      : rs_(rs), a_(config.offset_bandwidth), ratio_(config.offset_ratio), min_rotation_(config.min_rotation),
        notch_(config.offset_notch) {}
  void reset();
  /// v_applied: mean stator voltage over the period just ended; i_now: current at its end.
  const AlphaBeta& step(const AlphaBeta& v_applied, const AlphaBeta& i_now, double dt);
  const AlphaBeta& psi() const { return psi_; }
  double omega_s() const { return omega_; }  ///< filtered rotation speed of psi, elec rad/s
  const AlphaBeta& mean() const { return mean_; }  ///< low-passed mean of the estimate, Wb
  AlphaBeta voltage_offset() const;                 ///< integral correction, V (estimated offset)

 private:
  double rs_ = 0.0, a_ = 0.0, ratio_ = 0.1, min_rotation_ = 0.0;
  bool notch_ = false;
  Sogi notch_alpha_{1.0}, notch_beta_{1.0};
  double a_eff_ = 0.0;
  AlphaBeta psi_ = AlphaBeta::Zero();
  AlphaBeta mean_ = AlphaBeta::Zero();
  AlphaBeta mean_integral_ = AlphaBeta::Zero();
  AlphaBeta i_prev_ = AlphaBeta::Zero();
  bool first_ = true;
  double omega_ = 0.0;
  double rotation_ = 0.0;  ///< omega_ low-passed at 50 rad/s: gates and scales the drift loop
};

/// Fast rotor speed from the rotation of the rotor flux (voltage model),
/// for the transient part of a sensorless speed estimate.
///   psi_s = integral(v_s - Rs i_s), high-passed at wc = clamp(0.1 |w_psi|,
///           0.5, omega_c) rad/s (drift-free; no tuning frequency, so it works
///           at rest and while the FLL has not locked), with the high-pass
///           gain and phase at w_psi compensated,
///   psi_r = Lr/M (psi_s - sigma Ls i_s)  (the switching ripple of psi_s and
///           sigma Ls i_s cancels: the rotor flux is smooth),
///   optionally minus its DC (flux_dc_rejection, below),
///   w_psi = d angle(psi_r)/dt (angle increment per sample),
///   w_sl  = Rr Te / (3/2 p |psi_r|^2), Te = 3/2 p cross(psi_s, i_s)
///           (the dynamic slip of rotor-flux orientation, not a steady-state law),
///   omega_m = (w_psi - w_sl) / p, low-passed with tau (exact first-order
///           step), after an optional first low-pass stage prefilter_tau.
/// Discretisation: forward Euler integrator with the trapezoid Rs drop (v_s is
/// the period-mean voltage), backward-Euler high-pass.
struct RotorFluxSpeedConfig {
  double tau = 0.002;      ///< s, >= 0: low-pass of the speed (0 = none)
  double omega_c = 10.0;   ///< rad/s, > 0: cap of the integrator's high-pass corner
  /// s, >= 0 (0 = off): a first low-pass stage before tau. The per-sample
  /// angle increment carries the current noise times sigma Ls Lr / M divided
  /// by dt (a rising spectrum); two first-order stages cut it more than one
  /// of the same total lag (dtc-low-speed-sweep: 0.001 with tau 0.002).
  double prefilter_tau = 0.0;
  /// rad/s, >= 0 (0 = off): cap of the cut-off of a DC estimator on psi_r
  /// (DcRejection tuned to w_psi, cut-off min(cap, |w_psi| / 10), held below
  /// 2 Hz of rotation). A current-sensor offset i0 becomes the flux offset
  /// Rs i0 / wc of the high-passed integrator (plus sigma Ls i0): a constant
  /// vector that makes the estimated rotor-flux angle wobble at the stator
  /// frequency. The true rotor flux is a constant-amplitude rotating vector
  /// with no DC, so its DC is all error. 0.01 A offsets: the fast path's
  /// error at 200 rpm and the stator frequency fell from 13 to 2.5 rpm.
  double flux_dc_rejection = 0.0;
};

class RotorFluxSpeed {
 public:
  RotorFluxSpeed() = default;
  RotorFluxSpeed(const MotorParameters& motor, double tau, double omega_c = 10.0)
      : RotorFluxSpeed(motor, RotorFluxSpeedConfig{tau, omega_c}) {}
  RotorFluxSpeed(const MotorParameters& motor, const RotorFluxSpeedConfig& config);  ///< throws std::invalid_argument
  void reset();
  /// v_s, i_s amplitude-invariant alpha-beta; returns the mechanical speed, rad/s.
  double step(const AlphaBeta& v_s, const AlphaBeta& i_s, double dt);
  double omega_m() const { return omega_m_; }
  double omega_psi() const { return omega_psi_; }   ///< filtered rotation of psi_r, elec rad/s (signed)
  const AlphaBeta& psi_s() const { return psi_s_; }
  const AlphaBeta& psi_r() const { return psi_r_; }  ///< after the DC rejection, if on
  const AlphaBeta& flux_offset() const { return dc_.dc(); }  ///< DC removed from psi_r, Wb
  /// True once the rotor flux is large enough for its angle to mean something.
  bool valid() const { return valid_; }

 private:
  double rs_ = 0.0, rr_ = 0.0, lr_m_ = 1.0, sigma_ls_ = 0.0;
  int p_ = 2;
  RotorFluxSpeedConfig config_;
  DcRejection dc_;
  AlphaBeta psi_s_ = AlphaBeta::Zero(), psi_r_ = AlphaBeta::Zero(), i_prev_ = AlphaBeta::Zero();
  AlphaBeta hp_ = AlphaBeta::Zero();  ///< high-passed integral, before the gain/phase correction
  bool first_ = true, valid_ = false;
  double omega_m_ = 0.0, omega_psi_ = 0.0, pre_ = 0.0;
};

}  // namespace drivebench::core
