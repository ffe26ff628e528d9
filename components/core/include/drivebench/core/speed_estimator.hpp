#pragma once
// Sensorless speed estimators behind one interface, selected by config.
#include <cstdint>
#include <memory>
#include <vector>

#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct EstimatorInput {
  Abc i_abc = Abc::Zero();    ///< measured phase currents, A
  Abc v_abc = Abc::Zero();    ///< measured phase voltages, V
  double v_dc = 0.0;          ///< V
  double speed_reference = 0.0;  ///< mech rad/s; only used for the thesis' direction-from-reference option
};

struct EstimatorOutput {
  double frequency = 0.0;     ///< unsigned FLL frequency of the current fundamental, Hz
  double omega_s = 0.0;       ///< signed stator electrical pulsation, rad/s
  double slip = 0.0;          ///< per-unit slip used/estimated
  double omega_m = 0.0;       ///< estimated mechanical speed, rad/s (signed)
  AlphaBeta i_filtered = AlphaBeta::Zero();  ///< in-phase (alpha) and quadrature (beta) SOGI outputs, A
  double dc_offset = 0.0;     ///< estimated DC component of the current, A
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< stator flux estimate, Wb (zero if not estimated)
  double te = 0.0;            ///< torque estimate, N m (zero if not estimated)
  double theta = 0.0;         ///< electrical angle of the current fundamental, rad
  int direction = 1;          ///< +1 forward, -1 reverse
  bool valid = false;         ///< false while the input is too small / not locked
  std::uint32_t rejected_samples = 0;  ///< NaN/inf inputs skipped so far
};

struct EstimatorConfig {
  enum class Kind : std::uint8_t { SogiFll = 0, MesogiFll = 1, Mras = 2 };
  enum class Direction : std::uint8_t { FromSignals = 0, FromReference = 1 };
  /// Kind::SogiFll's slip: the thesis' fixed slip (eq. 3.11), or from torque
  /// and stator flux (eq. 4.17-4.22) computed on phasors of the one phase's
  /// current (the FLL's SOGI) and voltage (a second SOGI at the FLL pulsation).
  enum class SlipLaw : std::uint8_t { Fixed = 0, TorqueFlux = 1 };
  Kind kind = Kind::SogiFll;
  int phase = 0;                 ///< which phase current feeds the FLL (0 = a, 1 = b, 2 = c)
  double k = 0.4;                ///< SOGI damping gain (chapter 3); Table 4.2 uses 0.8
  double gamma = 40.0;           ///< normalised FLL gain Gamma, 1/s (chapter 3); Table 4.2 uses 50
  double omega_f = 2.0 * kPi * 30.0;  ///< ESOGI DC-estimator cut-off, rad/s
  std::vector<int> harmonics{5, 7, 11};  ///< MESOGI harmonic orders
  double fixed_slip = 0.02;      ///< slip of the fixed-slip law (thesis eq. 3.11)
  SlipLaw slip_law = SlipLaw::Fixed;  ///< Kind::SogiFll only (MESOGI-FLL always uses torque and flux)
  double f_min = 0.5, f_max = 200.0, f_init = 50.0;  ///< FLL clamps and start, Hz
  double min_amplitude = 0.05;   ///< A, below this the FLL is frozen (gating)
  Direction direction = Direction::FromSignals;
  // Added for Kind::MesogiFll and Kind::Mras (flux, torque, slip, MRAS):
  double flux_k = 1.0;             ///< gain of the flux-integrating ESOGIs (> 0)
  double torque_filter_tau = 0.01; ///< s, low-pass of Te and |psi_s| feeding the slip estimator (>= 0; 0 = none)
  double mras_kp = 100.0;          ///< MRAS adaptation P gain, rad/s per unit error (>= 0)
  double mras_ki = 20000.0;        ///< MRAS adaptation I gain, rad/s^2 per unit error (>= 0)
  double direction_tau = 0.02;     ///< s, filter of the phase-sequence direction detector (> 0)
  // Kind::MesogiFll only: fast path for closed-loop sensorless use. The FLL
  // speed lags the rotor by tens of ms (SOGI + FLL dynamics, ~1/Gamma), which
  // leaves a speed loop little phase margin. With speed_blend_tau > 0 the
  // output is the rotor-flux rotation speed (RotorFluxSpeed, ~ms lag) plus a
  // low-pass (speed_blend_tau) of the difference between the thesis estimate
  // and it: in steady state the output is the thesis' MESOGI-FLL estimate,
  // in transients the fast one. The FLL is then also re-seeded from the flux
  // rotation when it is more than 25 % + 2 Hz off for 20 ms (start from
  // rest, lost lock through zero speed).
  double speed_blend_tau = 0.0;    ///< s, >= 0; 0 = thesis estimate only
  double fast_speed_tau = 0.002;   ///< s, >= 0, low-pass of the fast rotor-flux speed
  double fast_prefilter_tau = 0.0; ///< s, >= 0, first low-pass stage of the fast speed (RotorFluxSpeedConfig; 0 = off)
  double fast_flux_dc_rejection = 0.0;  ///< rad/s, >= 0, DC rejection of the fast path's rotor flux (RotorFluxSpeedConfig; 0 = off)
  // Steadiness gate of the blend (0 = off, the bias always learns). After a
  // speed step the MESOGI-FLL estimate converges in about a second at
  // 200 rpm (SOGI settling ~2 / (k w) grows as the frequency falls), while
  // the fast path follows in ms; a bias learnt meanwhile carries the FLL's
  // transient error into the output for seconds (a 7 rpm sag at 200 rpm).
  // With a gate g > 0 the bias learns only while both estimates are steady:
  // |LPF_10ms(x) - LPF_200ms(x)| < g |LPF_200ms(x)| + 0.1 rad/s for each.
  double speed_blend_gate = 0.0;   ///< >= 0, relative band (0.005 in dtc-low-speed-sweep)
  // Kind::MesogiFll only: DC rejection of the measured i_s before the
  // flux, torque and fast-path speed (dc_rejection.hpp), tuned to the FLL
  // pulsation and learnt only after 0.5 s of FLL lock on the flux rotation
  // (open loop it removes a 0.1 A offset's fast-path ripple; in closed-loop
  // DTC it does not help yet: docs/estimators.md). The value is the cap of
  // the offset estimator's cut-off, rad/s (it is also at most |w_s| / 10);
  // 0 = off (the thesis path: the ESOGI flux is DC-immune, but the torque and
  // the fast path are not).
  double offset_rejection = 0.0;   ///< rad/s, >= 0
  // Kind::MesogiFll only, low-speed aids (docs/estimators.md, "Low-speed
  // sensorless DTC: offsets, voltage noise and the FLL's DC cut-off"):
  /// s, >= 0 (0 = off): current-sensor offset calibration while the measured
  /// voltage is below 5 % of Vdc after reset (the inverter off before the
  /// start); the mean current over the window is subtracted from then on
  /// (offset_calibration.hpp). The DTC does the same on its side
  /// (DtcConfig::offset_calibration_time), so both see the same currents.
  double offset_calibration_time = 0.0;
  /// Decode the measured phase voltages to the nearest inverter vector on a
  /// filtered Vdc (VoltageVectorDecoder): for DTC, which applies one vector
  /// per control period; the voltage sensors' noise then stays out of the flux.
  bool voltage_vectors = false;
  /// >= 0 (0 = off): the ESOGI DC cut-offs (FLL and flux) follow the FLL
  /// pulsation, min(omega_f, ratio x w) (MesogiFllConfig::omega_f_ratio).
  double dc_cutoff_ratio = 0.0;

  /// Chapter 4's FLL gains (Table 4.2: k 0.8, Gamma 50 1/s) for `kind`, everything else as above.
  static EstimatorConfig table_4_2(Kind kind = Kind::MesogiFll) {
    EstimatorConfig c;
    c.kind = kind;
    c.k = 0.8;
    c.gamma = 50.0;
    return c;
  }
};

class SpeedEstimator {
 public:
  virtual ~SpeedEstimator() = default;
  virtual void reset() = 0;
  virtual EstimatorOutput step(const EstimatorInput& in, double dt) = 0;
};

/// throws std::invalid_argument for an invalid config
std::unique_ptr<SpeedEstimator> make_speed_estimator(const EstimatorConfig& config, const MotorParameters& motor);

}  // namespace drivebench::core
