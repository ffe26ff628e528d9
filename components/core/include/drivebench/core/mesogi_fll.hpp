#pragma once
// Multiple enhanced SOGI with FLL (MESOGI-FLL, thesis section 4.3.1, Fig 4.7):
// an ESOGI for the fundamental plus plain SOGIs tuned to h * w for the
// harmonic orders h (default 5, 7, 11). Each unit's input is the measured
// signal minus the alpha outputs of all the other units (cross-feedback
// decoupling), so every unit sees its own component only.
//
// The FLL (eq. 4.14/4.15) uses the fundamental unit's error
//   e = u_1 - i_alpha1 - i_dc,   u_1 = i - sum_h i_alpha,h
// times the DC-free i_beta1, with the normalised gain k w Gamma / |i_ab1|^2.
// Using u_1 (the harmonic-cleaned input) rather than the raw i is what makes
// the frequency ripple-free under harmonics; with no harmonic units both are
// the same signal.
//
// Discretisation: every unit is the pre-warped Tustin SOGI. The decoupling
// network is an algebraic loop (each alpha[n] depends on its input at n); it
// is solved exactly each sample (linear in the unknown sum of alphas) instead
// of inserting a one-sample delay, so the decoupling stays exact up to the
// 11th harmonic at 10 kHz. The FLL integrator is forward Euler.
#include <cstdint>
#include <string>
#include <vector>

#include "drivebench/core/esogi.hpp"
#include "drivebench/core/sogi.hpp"

namespace drivebench::core {

struct MesogiFllConfig {
  double k = 0.8;                      ///< gain of every SOGI unit (Table 4.2)
  double gamma = 50.0;                 ///< normalised FLL gain Gamma, 1/s (Table 4.2)
  double omega_f = kTwoPi * 30.0;      ///< ESOGI DC-estimator cut-off, rad/s (Table 4.2: 30 Hz)
  /// >= 0 (0 = off, the fixed omega_f): the cut-off used is min(omega_f,
  /// omega_f_ratio x the FLL pulsation), updated every step. With a fixed
  /// 30 Hz the DC estimator's cut-off lies far above a low fundamental (5x
  /// at 6 Hz), and the FLL error e = u - alpha - dc is the SOGI error
  /// high-passed by s / (s + omega_f). Measured in dtc-low-speed-sweep at
  /// 150 rpm (6.2 Hz, DTC currents): the FLL reads 0.95 % high with 30 Hz,
  /// 0.09 % with ratio 0.3, and the MESOGI-FLL speed 2.2 % / 0.6 % high. On a
  /// clean 6.2 Hz sinusoid a ratio of 0.5 or more is unbiased, while 0.3
  /// settles 0.4 % high (why is not pinned down): the ratio trades the large
  /// bias on DTC currents for a small one.
  double omega_f_ratio = 0.0;
  std::vector<int> harmonics{5, 7, 11};  ///< harmonic orders (each >= 2, distinct)
  double f_min = 0.5, f_max = 200.0, f_init = 50.0;  ///< Hz
  double min_amplitude = 0.05;         ///< below this AC content of the input (fundamental output + out-of-band power) the FLL is frozen
};

struct MesogiFllOutput {
  double alpha = 0.0;      ///< fundamental, in phase
  double beta = 0.0;       ///< fundamental, quadrature, DC-free
  double dc = 0.0;         ///< estimated DC offset
  double omega = 0.0;      ///< rad/s (unsigned)
  double frequency = 0.0;  ///< Hz
  double amplitude = 0.0;  ///< sqrt(alpha^2 + beta^2)
  double theta = 0.0;      ///< atan2(beta, alpha)
  double error = 0.0;      ///< FLL error e
  double ac_amplitude = 0.0;  ///< AC content of the input seen by the gate
  bool gated = false;
  bool rejected = false;
};

std::vector<std::string> validate(const MesogiFllConfig& c);

class MesogiFll {
 public:
  /// throws std::invalid_argument for an invalid config
  explicit MesogiFll(const MesogiFllConfig& config = {});
  void reset();
  MesogiFllOutput step(double v, double dt);

  const MesogiFllConfig& config() const { return config_; }
  double omega() const { return omega_; }
  double dc_cutoff() const { return fundamental_.omega_f(); }  ///< rad/s, the ESOGI DC cut-off in use (omega_f_ratio)
  /// Re-seeds the FLL frequency (clamped to [f_min, f_max]), e.g. from an
  /// aiding estimate when the FLL has lost lock; the SOGI states are kept.
  void set_omega(double omega);
  std::uint32_t rejected_samples() const { return rejected_; }
  /// alpha output of harmonic unit j (order config().harmonics[j])
  double harmonic_alpha(std::size_t j) const { return harmonics_[j].alpha(); }
  /// false while harmonic unit j is switched off (its order times the frequency is too close to Nyquist)
  bool harmonic_active(std::size_t j) const { return active_[j] != 0; }

 private:
  MesogiFllConfig config_;
  Esogi fundamental_;
  std::vector<Sogi> harmonics_;
  std::vector<Sogi::Coefficients> coeffs_;  ///< scratch, one per harmonic unit
  std::vector<double> free_;                 ///< scratch
  std::vector<unsigned char> active_;        ///< unit below Nyquist this sample
  double omega_ = 0.0;
  double pending_dt_ = 0.0;
  FllGate gate_;  ///< out-of-band power of the fundamental unit's error
  double floor_ = 1e-12;
  std::uint32_t rejected_ = 0;
  MesogiFllOutput last_{};
};

}  // namespace drivebench::core
