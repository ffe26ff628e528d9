#pragma once
// Linear stability of the V/f speed loop (thesis section 3.5).
//
// Loop: PI Gp = kp + ki/s, mechanics Gm = 1/(J s + Cf), speed-estimator
// filter Gf = Gamma/(s + Gamma) in the feedback path (the FLL's first-order
// behaviour). Closing the loop gives the characteristic polynomial (eq. 3.13)
//   J s^3 + (J Gamma + Cf) s^2 + Gamma (Cf + kp) s + Gamma ki.
// Poles are the eigenvalues of its companion matrix (Eigen). Routh-Hurwitz for
// a cubic a3 s^3 + a2 s^2 + a1 s + a0 with a3 > 0: all a_i > 0 and
// a2 a1 > a3 a0, i.e. ki < (J Gamma + Cf)(Cf + kp) / J.
#include <array>
#include <complex>
#include <vector>

namespace drivebench::core {

struct SpeedLoopModel {
  double J = 0.0023;   ///< kg m^2
  double Cf = 0.0008;  ///< N m s/rad
  double gamma = 50.0; ///< feedback filter pole, 1/s
};

/// Coefficients {a3, a2, a1, a0} of eq. 3.13.
std::array<double, 4> characteristic_polynomial(const SpeedLoopModel& m, double kp, double ki);
/// The three closed-loop poles (companion-matrix eigenvalues), sorted by real part, largest first.
std::array<std::complex<double>, 3> speed_loop_poles(const SpeedLoopModel& m, double kp, double ki);
/// All poles strictly in the left half plane (max real part < -margin).
bool speed_loop_stable(const SpeedLoopModel& m, double kp, double ki, double margin = 0.0);
/// Routh closed form of the largest stable ki for this kp (0 if none).
double routh_max_ki(const SpeedLoopModel& m, double kp);
/// Same boundary found numerically: bisection on ki of the pole test, within [0, ki_hi].
double bisection_max_ki(const SpeedLoopModel& m, double kp, double ki_hi = 1e3, double rel_tol = 1e-10);

struct StabilityQuery {
  SpeedLoopModel model;
  double kp_min = 0.001, kp_max = 10.0;   ///< sweep range of kp (log-spaced)
  double ki_min = 1e-6, ki_max = 1.0;     ///< sweep range of ki (log-spaced)
  int points = 41;                         ///< samples per range, >= 2
  double kp_value = 0.0024;                ///< operating point
  double ki_value = 0.0001;
};

struct StabilityPoint {
  double kp = 0.0, ki = 0.0;
  bool stable = false;
  double max_real_pole = 0.0;
};

struct BoundaryPoint {
  double kp = 0.0;
  double ki_max_routh = 0.0;
  double ki_max_bisection = 0.0;
};

struct StabilityReport {
  std::array<std::complex<double>, 3> poles{};  ///< at (kp_value, ki_value)
  bool stable = false;
  double ki_max_routh = 0.0;       ///< for kp_value
  double ki_max_bisection = 0.0;   ///< for kp_value
  std::vector<StabilityPoint> kp_sweep;  ///< ki = ki_value, kp over [kp_min, kp_max]
  std::vector<StabilityPoint> ki_sweep;  ///< kp = kp_value, ki over [ki_min, ki_max]
  std::vector<BoundaryPoint> boundary;   ///< largest stable ki over the kp range
  bool stable_over_kp_range = false;     ///< every kp_sweep point stable
};

/// What `drivebench stability` prints. Throws std::invalid_argument for a bad query.
StabilityReport analyse_speed_loop(const StabilityQuery& q);

}  // namespace drivebench::core
