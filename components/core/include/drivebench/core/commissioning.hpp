#pragma once
// Automatic identification run ("ID run") of an induction motor, driven only
// through the inverter command and the measurements, as a drive does at
// commissioning: thesis section 2.3 done by the machine against whatever plant
// is on the bus (the emulator or a hardware bridge).
//
// Sequence (each step of it checks current, voltage and speed limits and
// aborts with the inverter disabled on a violation):
//   1. DC test: a DC voltage vector on the alpha axis, current-regulated to the
//      test current; Rs = v_alpha / i_alpha (amplitude-invariant Clarke, so the
//      alpha values are phase-a values of the star equivalent).
//   2. Standstill test: single-axis (alpha) AC injection at a few frequencies.
//      A pulsating field gives no torque on a rotor at rest, and the brake
//      holds the shaft as well; each frequency gives one complex impedance at
//      slip 1. The low frequencies see Ls, the high ones the leakage.
//   3. (rotating run) V/f acceleration to the rated frequency, then the
//      no-load test at several voltages: complex impedance at the measured
//      slip, input power, reactive power.
//   4. (rotating run) Deceleration test: the inverter is disabled and the
//      coast-down ln(omega(t)) gives the mechanical time constant J / Cf.
// Evaluation (evaluate_commissioning): Ls (= Lr), M and Rr by a least-squares
// fit of the T-equivalent circuit to every impedance point; the no-load loss
// split P0 - P_js = a V^2 + Cf Omega^2 / (1 - s) (iron loss ~ V^2, viscous
// friction ~ Omega^2) gives Cf, and J = Cf tau. The thesis' approximations
// (blocked-rotor Req, Leq; the P_f against V^2 line) are reported alongside.
//
// Only terminal quantities are identifiable: the split of the leakage between
// stator and rotor is assumed equal (Ls = Lr), as the thesis does.
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "drivebench/core/motor_identification.hpp"
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::core {

/// What a drive asks of the user before an ID run: the nameplate, nothing else.
struct Nameplate {
  std::string name;
  double rated_power = 0.0;      ///< W
  double rated_voltage = 0.0;    ///< V RMS, phase (star)
  double rated_current = 0.0;    ///< A RMS, phase
  double rated_speed = 0.0;      ///< mechanical rad/s
  double rated_frequency = 0.0;  ///< Hz
  int pole_pairs = 0;
  static Nameplate of(const MotorParameters& m);
};

struct CommissioningLimits {
  double max_current = 0.0;       ///< A peak on any phase; 0: 2 x the rated peak current
  double max_voltage = 0.0;       ///< V phase peak commanded (clamped); 0: 1.05 x the rated peak voltage
  double max_speed = 0.0;         ///< mechanical rad/s; 0: 1.15 x the synchronous speed
  double standstill_speed = 2.0;  ///< mechanical rad/s allowed while the rotor must stand still
};

struct CommissioningConfig {
  Nameplate nameplate;
  bool standstill = false;            ///< standstill run only: no rotation, J and Cf not identified
  double dc_current = 0.0;            ///< A in phase a during the DC test; 0: the rated peak current
  double dc_time = 1.0;               ///< s of DC test (the last 30 % is measured)
  double rest_time = 0.2;             ///< s of zero voltage between tests (currents decay)
  std::vector<double> injection_frequencies{2.0, 10.0, 50.0};  ///< Hz, standstill test
  double injection_current = 0.0;     ///< A peak of the injected current; 0: the rated peak current
  int injection_periods = 2;          ///< measured periods per frequency (at least 0.1 s is measured)
  double brake_torque = 2.0;          ///< N m asked of the brake while the rotor must stand still
  double ramp_time = 1.5;             ///< s, V/f ramp from 0 to the rated frequency
  std::vector<double> no_load_voltages{1.0, 0.85, 0.7, 0.55};  ///< fractions of the rated voltage
  double settle_time = 0.5;           ///< s before each no-load measurement
  int no_load_periods = 10;           ///< measured periods per no-load point
  double coast_end_fraction = 0.4;    ///< the coast-down ends below this fraction of its start speed
  double coast_max_time = 6.0;        ///< s, longest coast-down
  CommissioningLimits limits;
};

/// Empty when valid; otherwise problems naming the field ("dc_time must be > 0 (got 0)").
std::vector<std::string> validate(const CommissioningConfig& c);

/// One measurement as the commissioning run sees it (the Measurements topic).
struct CommissioningInput {
  double t = 0.0;             ///< sample instant t_k, s
  Abc i_abc = Abc::Zero();    ///< phase currents at t_k, A
  Abc v_abc = Abc::Zero();    ///< phase voltages, mean over the period ending at t_k, V
  double v_dc = 0.0;          ///< DC-link voltage, V
  double speed = 0.0;         ///< mechanical rad/s (encoder)
  bool inverter_enabled = false;
  std::uint32_t faults = 0;   ///< latched plant fault bits
};

struct CommissioningOutput {
  InverterCommand inverter;   ///< duty cycles (Kind::Duty), or disabled
  double load_torque = 0.0;   ///< brake demand, N m
};

enum class CommissioningStage : std::uint8_t { DcTest, Standstill, Acceleration, NoLoad, CoastDown, Done, Aborted };
const char* to_string(CommissioningStage s);

/// One steady-state AC operating point (fundamental phasors, per phase).
struct ImpedancePoint {
  double frequency = 0.0;               ///< Hz actually applied (an integer number of samples per period)
  double slip = 1.0;                    ///< 1 at standstill
  std::complex<double> impedance;       ///< V / I, ohm
  double voltage = 0.0;                 ///< V RMS phase
  double current = 0.0;                 ///< A RMS phase
  double power = 0.0;                   ///< W, three-phase (rotating points)
  double reactive_power = 0.0;          ///< VAR, three-phase (rotating points)
  double speed = 0.0;                   ///< mean mechanical rad/s
};

/// Everything the run measured; evaluate_commissioning() turns it into parameters.
struct CommissioningRecord {
  double dc_voltage = 0.0;   ///< mean v_alpha over the DC window, V
  double dc_current = 0.0;   ///< mean i_alpha, A
  std::vector<ImpedancePoint> standstill;
  std::vector<ImpedancePoint> no_load;
  std::vector<double> coast_time;   ///< s since the inverter was disabled
  std::vector<double> coast_speed;  ///< mechanical rad/s
};

/// The run as a state machine: one step() per control period, the command it
/// returns applies over the next period.
class CommissioningRun {
 public:
  /// Throws std::invalid_argument when validate() finds problems or dt <= 0.
  CommissioningRun(const CommissioningConfig& config, double dt);
  void reset();
  CommissioningOutput step(const CommissioningInput& in);
  CommissioningStage stage() const { return stage_; }
  bool finished() const { return stage_ == CommissioningStage::Done || stage_ == CommissioningStage::Aborted; }
  const std::string& abort_reason() const { return abort_reason_; }
  const CommissioningRecord& record() const { return record_; }
  /// Upper bound of the run's length, s (the coast-down counted at its maximum).
  double planned_duration() const;
  const CommissioningConfig& config() const { return c_; }

 private:
  struct Phasors {
    double omega = 0.0;
    double t0 = 0.0;
    std::complex<double> v, i;
    double speed = 0.0;
    int n = 0;
    void clear(double w) { omega = w; v = i = 0.0; speed = 0.0; n = 0; }
  };
  CommissioningOutput abort(const std::string& reason);
  CommissioningOutput command(const AlphaBeta& v, double vdc, double load);
  CommissioningOutput disabled(double load);
  void enter(CommissioningStage s, double t);
  int samples_per_period(double f) const;
  void accumulate(Phasors& p, const CommissioningInput& in, bool single_axis) const;
  ImpedancePoint point(const Phasors& p, bool single_axis, double slip) const;

  CommissioningConfig c_;
  double dt_;
  double max_current_, max_voltage_, max_speed_;
  CommissioningStage stage_ = CommissioningStage::DcTest;
  std::string abort_reason_;
  CommissioningRecord record_;
  double stage_t0_ = 0.0;       // time the stage began
  bool started_ = false;
  int enabled_steps_ = 0;       // consecutive periods the run has commanded the inverter on
  // DC test
  double dc_integral_ = 0.0;
  double dc_v_sum_ = 0.0, dc_i_sum_ = 0.0;
  int dc_n_ = 0;
  double rs_estimate_ = 0.0;
  // Standstill and no-load: index of the frequency / voltage, sub-phase, sample counter.
  std::size_t index_ = 0;
  int phase_ = 0;
  int phase_samples_ = 0;
  double amplitude_ = 0.0;      // V peak of the injection / no-load voltage
  double theta_ = 0.0;          // electrical angle of the applied voltage
  double frequency_ = 0.0;      // Hz of the current sub-test
  Phasors acc_;
  std::vector<double> no_load_order_;
  double coast_start_speed_ = 0.0;
};

struct CommissioningResult {
  MotorParameters motor;        ///< the nameplate with Rs, Rr, Ls, Lr, M (and J, Cf if identified)
  double Rs = 0.0;              ///< ohm, DC test
  // T-equivalent fit (Lr = Ls) to every impedance point.
  double Ls = 0.0, M = 0.0, Rr = 0.0;
  std::vector<double> fit_residuals;  ///< |Z_model - Z_measured| / |Z_measured| per point (standstill, then no-load)
  double fit_rms = 0.0;
  // The thesis' blocked-rotor approximations at the highest standstill frequency.
  double Req = 0.0;             ///< ohm, Re Z
  double Leq = 0.0;             ///< H, Im Z / omega
  // Loss split of the no-load points (rotating run).
  double iron_loss_coefficient = 0.0;  ///< a in P_fe = a V^2 (V RMS phase), W/V^2
  std::vector<double> loss_residuals;  ///< W per no-load point
  LineFit loss_line;                   ///< thesis: P_f against V0^2, intercept = mechanical loss
  double mechanical_loss = 0.0;        ///< W, Cf Omega^2 at the first no-load point
  bool mechanics_identified = false;
  double tau = 0.0;             ///< s, mechanical time constant J / Cf of the coast-down
  double coast_rms_residual = 0.0;  ///< of ln(omega)
  double J = 0.0, Cf = 0.0;
  std::vector<std::string> notes;
};

/// Turns a finished run's record into parameters; `base` supplies J and Cf
/// when the run was a standstill one. Throws IdentificationError naming what
/// is missing or impossible.
CommissioningResult evaluate_commissioning(const CommissioningRecord& r, const Nameplate& np, const MotorParameters& base);

}  // namespace drivebench::core
