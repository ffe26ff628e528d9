#include "drivebench/core/flux_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drivebench::core {

namespace {
StatorFluxEstimatorConfig from_motor(const MotorParameters& m, double k, double omega_f) {
  StatorFluxEstimatorConfig c;
  c.Rs = m.Rs;
  c.pole_pairs = m.pole_pairs;
  c.k = k;
  c.omega_f = omega_f;
  return c;
}
}  // namespace

StatorFluxEstimator::StatorFluxEstimator(const StatorFluxEstimatorConfig& config)
    : config_(config), alpha_axis_(config.k, config.omega_f), beta_axis_(config.k, config.omega_f) {
  if (!(config.Rs >= 0.0) || !std::isfinite(config.Rs)) throw std::invalid_argument("StatorFluxEstimator: Rs >= 0");
  if (config.pole_pairs < 1) throw std::invalid_argument("StatorFluxEstimator: pole_pairs >= 1");
  if (!(config.k > 0.0) || !(config.omega_f > 0.0) || !(config.omega_min > 0.0))
    throw std::invalid_argument("StatorFluxEstimator: k, omega_f and omega_min must be > 0");
}

StatorFluxEstimator::StatorFluxEstimator(const MotorParameters& motor, double k, double omega_f)
    : StatorFluxEstimator(from_motor(motor, k, omega_f)) {}

void StatorFluxEstimator::reset() {
  alpha_axis_.reset();
  beta_axis_.reset();
}

StatorFluxOutput StatorFluxEstimator::step(const AlphaBeta& v_s, const AlphaBeta& i_s, double omega, double dt) {
  const double w = std::max(std::abs(omega), config_.omega_min);
  StatorFluxOutput o;
  o.emf = v_s - config_.Rs * i_s;
  const auto c = alpha_axis_.sogi().coefficients(w, dt);  // both axes share one tan()
  const double qa = alpha_axis_.step(o.emf[0], c, dt).beta;
  const double qb = beta_axis_.step(o.emf[1], c, dt).beta;
  o.psi_s = AlphaBeta(qa, qb) / w;
  o.magnitude = o.psi_s.norm();
  o.te = 1.5 * config_.pole_pairs * cross(o.psi_s, i_s);
  return o;
}

}  // namespace drivebench::core
