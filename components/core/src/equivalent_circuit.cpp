#include "drivebench/core/equivalent_circuit.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

EquivalentCircuit::EquivalentCircuit(const MotorParameters& params) : p_(params) {
  const auto errors = validate(params);
  if (!errors.empty()) {
    std::string msg = "EquivalentCircuit: invalid motor parameters:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
}

OperatingPoint EquivalentCircuit::at_speed(double v_rms, double f, double omega_m) const {
  if (!(f > 0.0) || !std::isfinite(f)) throw std::invalid_argument("EquivalentCircuit: f must be > 0 Hz");
  using C = std::complex<double>;
  const double ws = kTwoPi * f;
  const double s = (ws - p_.pole_pairs * omega_m) / ws;
  const C zs(p_.Rs, ws * (p_.Ls - p_.M));
  const C zm(0.0, ws * p_.M);
  const C yr = s / C(p_.Rr, s * ws * (p_.Lr - p_.M));
  const C z = zs + zm / (1.0 + zm * yr);
  const C is = v_rms / z;
  const C ir = is * zm * yr / (1.0 + zm * yr);
  OperatingPoint op;
  op.speed = omega_m;
  op.slip = s;
  op.current_rms = std::abs(is);
  op.input_power = 3.0 * std::real(v_rms * std::conj(is));
  const double p_ag = op.input_power - 3.0 * p_.Rs * std::norm(is);
  op.torque = p_.pole_pairs * p_ag / ws;
  op.copper_losses = 3.0 * (p_.Rs * std::norm(is) + p_.Rr * std::norm(ir));
  op.friction_losses = p_.Cf * omega_m * omega_m;
  op.shaft_torque = op.torque - p_.Cf * omega_m;
  op.output_power = op.shaft_torque * omega_m;
  const double s_apparent = 3.0 * v_rms * op.current_rms;
  op.power_factor = s_apparent > 0.0 ? op.input_power / s_apparent : 0.0;
  op.efficiency = (op.input_power > 0.0 && op.output_power > 0.0) ? op.output_power / op.input_power : 0.0;
  return op;
}

double EquivalentCircuit::breakdown_speed(double v_rms, double f) const {
  // Golden-section search of Te over (0, synchronous] (Te is unimodal in the slip there).
  const double w_sync = kTwoPi * f / p_.pole_pairs;
  double a = 0.0, b = w_sync;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = at_speed(v_rms, f, x1).torque, f2 = at_speed(v_rms, f, x2).torque;
  for (int k = 0; k < 200 && b - a > 1e-12 * w_sync; ++k) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = at_speed(v_rms, f, x2).torque;
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = at_speed(v_rms, f, x1).torque;
    }
  }
  return 0.5 * (a + b);
}

double EquivalentCircuit::speed_for_load(double v_rms, double f, double t_load) const {
  // Bisection of Te - Cf Omega - T_load on [breakdown, synchronous], where it decreases monotonically.
  double lo = breakdown_speed(v_rms, f), hi = kTwoPi * f / p_.pole_pairs;
  auto g = [&](double w) { return at_speed(v_rms, f, w).shaft_torque - t_load; };
  if (g(lo) < 0.0) throw std::domain_error("EquivalentCircuit: load exceeds the breakdown torque");
  if (g(hi) > 0.0) return hi;  // a driving load would push it above synchronous speed
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace drivebench::core
