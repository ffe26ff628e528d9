#pragma once
// Value types of the drive: stationary-frame (alpha-beta) pairs, three-phase
// (abc) triples and the transforms between them.
//
// Clarke scaling used everywhere in drivebench: AMPLITUDE-INVARIANT (factor
// 2/3, thesis eq. 4.11/4.12). A balanced set of peak amplitude X maps to an
// alpha-beta vector of magnitude X, and the torque is
//   Te = 3/2 * p * (psi_alpha * i_beta - psi_beta * i_alpha).
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace drivebench::core {

using AlphaBeta = Eigen::Vector2d;  ///< stationary frame (alpha, beta)
using Dq = Eigen::Vector2d;         ///< rotating frame (d, q)
using Abc = Eigen::Vector3d;        ///< phase quantities (a, b, c)

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kSqrt3 = std::numbers::sqrt3;

/// Amplitude-invariant Clarke transform (zero-sequence dropped).
inline AlphaBeta clarke(const Abc& x) {
  return {(2.0 * x[0] - x[1] - x[2]) / 3.0, (x[1] - x[2]) / kSqrt3};
}

/// Inverse amplitude-invariant Clarke transform (no zero-sequence component).
inline Abc inverse_clarke(const AlphaBeta& v) {
  return {v[0], -0.5 * v[0] + 0.5 * kSqrt3 * v[1], -0.5 * v[0] - 0.5 * kSqrt3 * v[1]};
}

/// Stationary -> rotating frame at angle theta (d axis at theta).
inline Dq park(const AlphaBeta& v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v[0] + s * v[1], -s * v[0] + c * v[1]};
}

/// Rotating -> stationary frame.
inline AlphaBeta inverse_park(const Dq& v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v[0] - s * v[1], s * v[0] + c * v[1]};
}

/// Multiplication by j (rotation by +90 degrees) of a complex-like pair.
inline AlphaBeta rotate90(const AlphaBeta& v) { return {-v[1], v[0]}; }

/// z-component of the cross product a x b (a_alpha b_beta - a_beta b_alpha).
inline double cross(const AlphaBeta& a, const AlphaBeta& b) { return a[0] * b[1] - a[1] * b[0]; }

inline constexpr double rpm_to_rad_s(double rpm) { return rpm * kTwoPi / 60.0; }
inline constexpr double rad_s_to_rpm(double w) { return w * 60.0 / kTwoPi; }

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, kTwoPi);
  return a <= -kPi ? a + kTwoPi : a;
}

}  // namespace drivebench::core
