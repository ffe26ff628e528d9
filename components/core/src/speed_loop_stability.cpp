#include "drivebench/core/speed_loop_stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

std::array<double, 4> characteristic_polynomial(const SpeedLoopModel& m, double kp, double ki) {
  return {m.J, m.J * m.gamma + m.Cf, m.gamma * (m.Cf + kp), m.gamma * ki};
}

std::array<std::complex<double>, 3> speed_loop_poles(const SpeedLoopModel& m, double kp, double ki) {
  const auto a = characteristic_polynomial(m, kp, ki);
  // Companion matrix of the monic polynomial s^3 + c2 s^2 + c1 s + c0.
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = -a[1] / a[0];
  c(0, 1) = -a[2] / a[0];
  c(0, 2) = -a[3] / a[0];
  c(1, 0) = 1.0;
  c(2, 1) = 1.0;
  const Eigen::EigenSolver<Eigen::Matrix3d> es(c, false);
  std::array<std::complex<double>, 3> p{es.eigenvalues()[0], es.eigenvalues()[1], es.eigenvalues()[2]};
  std::sort(p.begin(), p.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() > y.real() : x.imag() > y.imag();
  });
  return p;
}

bool speed_loop_stable(const SpeedLoopModel& m, double kp, double ki, double margin) {
  return speed_loop_poles(m, kp, ki)[0].real() < -margin;
}

double routh_max_ki(const SpeedLoopModel& m, double kp) {
  const auto a = characteristic_polynomial(m, kp, 1.0);
  if (!(a[1] > 0.0) || !(a[2] > 0.0)) return 0.0;
  return a[1] * a[2] / (a[0] * m.gamma);
}

double bisection_max_ki(const SpeedLoopModel& m, double kp, double ki_hi, double rel_tol) {
  // ki = 0 puts a pole at the origin (marginal), so start just above it.
  double lo = 0.0, hi = ki_hi;
  if (speed_loop_stable(m, kp, hi)) return hi;
  if (!speed_loop_stable(m, kp, hi * 1e-12)) return 0.0;
  lo = hi * 1e-12;
  while (hi - lo > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    (speed_loop_stable(m, kp, mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
double log_point(double a, double b, int k, int n) { return a * std::pow(b / a, static_cast<double>(k) / (n - 1)); }
StabilityPoint point(const SpeedLoopModel& m, double kp, double ki) {
  const double re = speed_loop_poles(m, kp, ki)[0].real();
  return {kp, ki, re < 0.0, re};
}
}  // namespace

StabilityReport analyse_speed_loop(const StabilityQuery& q) {
  const auto& m = q.model;
  if (!(m.J > 0.0) || !(m.Cf >= 0.0) || !(m.gamma > 0.0))
    throw std::invalid_argument("stability: J and gamma must be > 0, Cf >= 0");
  if (!(q.kp_min > 0.0) || !(q.kp_max >= q.kp_min) || !(q.ki_min > 0.0) || !(q.ki_max >= q.ki_min))
    throw std::invalid_argument("stability: ranges must be positive with min <= max (log-spaced sweeps)");
  if (q.points < 2 || q.points > 100000) throw std::invalid_argument("stability: points must be in [2, 100000]");
  if (!(q.kp_value >= 0.0) || !(q.ki_value >= 0.0)) throw std::invalid_argument("stability: kp, ki must be >= 0");

  StabilityReport r;
  r.poles = speed_loop_poles(m, q.kp_value, q.ki_value);
  r.stable = r.poles[0].real() < 0.0;
  r.ki_max_routh = routh_max_ki(m, q.kp_value);
  r.ki_max_bisection = bisection_max_ki(m, q.kp_value, std::max(1e3, 10.0 * r.ki_max_routh));
  r.stable_over_kp_range = true;
  for (int k = 0; k < q.points; ++k) {
    const double kp = log_point(q.kp_min, q.kp_max, k, q.points);
    r.kp_sweep.push_back(point(m, kp, q.ki_value));
    r.stable_over_kp_range = r.stable_over_kp_range && r.kp_sweep.back().stable;
    const double routh = routh_max_ki(m, kp);
    r.boundary.push_back({kp, routh, bisection_max_ki(m, kp, std::max(1e3, 10.0 * routh))});
    r.ki_sweep.push_back(point(m, q.kp_value, log_point(q.ki_min, q.ki_max, k, q.points)));
  }
  return r;
}

}  // namespace drivebench::core
