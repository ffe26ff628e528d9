#include "drivebench/core/estimator_map.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/inverter.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/vf_controller.hpp"

namespace drivebench::core {
namespace {

void check_config(const EstimatorMapConfig& c) {
  const auto motor_errors = validate(c.motor);
  if (!motor_errors.empty()) throw std::invalid_argument("EstimatorMapConfig: motor: " + motor_errors.front());
  if (!(c.dt > 0.0) || !std::isfinite(c.dt)) throw std::invalid_argument("EstimatorMapConfig: dt must be > 0");
  if (!(c.settle_time >= 0.0) || !(c.window >= 10.0 * c.dt))
    throw std::invalid_argument("EstimatorMapConfig: settle_time must be >= 0 and window at least 10 periods");
  if (!(c.vdc > 0.0) || !(c.boost >= 0.0)) throw std::invalid_argument("EstimatorMapConfig: vdc > 0, boost >= 0");
  if (c.estimators.empty()) throw std::invalid_argument("EstimatorMapConfig: no estimator selected");
}

/// The V/f law of the drive: boost + rated V/f, limited to the linear SVPWM range.
VfLaw vf_law(const EstimatorMapConfig& c) {
  return {c.boost, std::sqrt(2.0) * c.motor.rated_voltage / (kTwoPi * c.motor.rated_frequency),
          0.999 * c.vdc / std::sqrt(3.0)};
}

/// Slip pulsation (electrical rad/s) at which the V/f supply holds `load` at
/// mechanical speed omega_m, from the equivalent circuit (same model as the plant).
double slip_pulsation_for_load(const EstimatorMapConfig& c, double omega_m, double load) {
  const EquivalentCircuit ec(c.motor);
  const VfLaw law = vf_law(c);
  const double p = c.motor.pole_pairs;
  auto shaft = [&](double w_sl) {
    const double ws = p * omega_m + w_sl;
    return ec.at_speed(law(ws) / std::sqrt(2.0), ws / kTwoPi, omega_m).shaft_torque;
  };
  // Torque rises with the slip up to breakdown, which lies below Rr / (sigma Lr)
  // (the leakage-only limit); find the breakdown on a grid, then bisect below it.
  const double w_hi = c.motor.Rr / (c.motor.sigma() * c.motor.Lr);
  double w_bd = 0.0, t_bd = shaft(0.0);
  for (int i = 1; i <= 400; ++i) {
    const double w = w_hi * i / 400.0;
    const double t = shaft(w);
    if (t > t_bd) {
      t_bd = t;
      w_bd = w;
    }
  }
  if (load > t_bd || load < shaft(0.0))
    throw std::domain_error("load " + std::to_string(load) + " N m cannot be held at " +
                            std::to_string(rad_s_to_rpm(omega_m)) + " rpm by the V/f supply (range " +
                            std::to_string(shaft(0.0)) + " .. " + std::to_string(t_bd) + " N m)");
  double lo = 0.0, hi = w_bd;
  for (int i = 0; i < 100 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (shaft(mid) < load ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

const char* estimator_kind_name(EstimatorConfig::Kind kind) {
  switch (kind) {
    case EstimatorConfig::Kind::MesogiFll:
      return "mesogi";
    case EstimatorConfig::Kind::SogiFll:
      return "sogi";
    case EstimatorConfig::Kind::Mras:
      return "mras";
  }
  return "?";
}

EstimatorConfig estimator_map_settings(EstimatorConfig::Kind kind) {
  if (kind == EstimatorConfig::Kind::MesogiFll) return EstimatorConfig::table_4_2();
  EstimatorConfig c;
  c.kind = kind;
  return c;
}

EstimatorMapPoint run_estimator_point(const EstimatorMapConfig& c, double speed_rpm, double load) {
  check_config(c);
  if (!(speed_rpm > 0.0) || !std::isfinite(load)) throw std::invalid_argument("estimator map: speed must be > 0 rpm");
  const double omega_m = rpm_to_rad_s(speed_rpm);
  const double p = c.motor.pole_pairs;
  const double ws = p * omega_m + slip_pulsation_for_load(c, omega_m, load);
  const double v_peak = vf_law(c)(ws);

  PlantConfig pc;
  pc.motor = c.motor;
  pc.substeps = c.substeps;
  pc.inverter.vdc = c.vdc;
  pc.load.kind = LoadModelConfig::Kind::Ideal;
  pc.mechanics.imposed_speed = true;
  pc.protection.max_current = 40.0;
  pc.sensors = c.sensors;
  Plant plant(pc);

  std::vector<std::unique_ptr<SpeedEstimator>> estimators;
  for (auto kind : c.estimators) estimators.push_back(make_speed_estimator(estimator_map_settings(kind), c.motor));

  EstimatorMapPoint pt;
  pt.speed_rpm = speed_rpm;
  pt.load = load;
  pt.supply_hz = ws / kTwoPi;
  pt.supply_v = v_peak;
  pt.slip = (ws - p * omega_m) / ws;
  const std::size_t ne = estimators.size();
  std::vector<double> sum_w(ne, 0.0), sum_slip(ne, 0.0), sum_psi(ne, 0.0), peak(ne, 0.0), flux_peak(ne, 0.0), sum_dc(ne, 0.0);
  std::vector<bool> valid(ne, true);

  const long n_settle = std::lround(c.settle_time / c.dt);
  const long n_window = std::lround(c.window / c.dt);
  double sum_load = 0.0, sum_true_psi = 0.0;
  for (long k = 0; k < n_settle + n_window; ++k) {
    const PlantMeasurement m = plant.measure();
    const EstimatorInput ein = estimator_input(m);
    const bool scoring = k >= n_settle;
    const PlantTruth truth = plant.truth();
    for (std::size_t e = 0; e < ne; ++e) {
      const EstimatorOutput o = estimators[e]->step(ein, c.dt);
      if (!scoring) continue;
      sum_w[e] += o.omega_m;
      sum_slip[e] += o.slip;
      sum_psi[e] += o.psi_s.norm();
      sum_dc[e] += o.dc_offset;
      peak[e] = std::max(peak[e], std::abs(o.omega_m - truth.omega_m));
      flux_peak[e] = std::max(flux_peak[e], std::abs(o.psi_s.norm() - truth.psi_s.norm()));
      valid[e] = valid[e] && o.valid;
    }
    if (scoring) {
      sum_load += truth.t_load;
      sum_true_psi += truth.psi_s.norm();
    }
    // Voltage vector at the middle of the period (averaged inverter: the mean).
    const double th = ws * (truth.t + 0.5 * c.dt);
    PlantInput in;
    in.inverter.enable = true;
    in.inverter.duty = svpwm_duty(inverse_clarke(AlphaBeta(v_peak * std::cos(th), v_peak * std::sin(th))), c.vdc);
    in.imposed_speed = omega_m;
    plant.step(in, c.dt);
  }
  const double n = static_cast<double>(n_window);
  pt.t_load = sum_load / n;
  pt.psi_s = sum_true_psi / n;
  for (std::size_t e = 0; e < ne; ++e) {
    EstimatorScore s;
    s.kind = c.estimators[e];
    const double w = sum_w[e] / n;
    s.speed_rpm = rad_s_to_rpm(w);
    s.slip = sum_slip[e] / n;
    s.dc_offset = sum_dc[e] / n;
    s.speed_error_pct = 100.0 * (w - omega_m) / omega_m;
    s.speed_peak_error_pct = 100.0 * peak[e] / omega_m;
    s.slip_error_pct = 100.0 * (s.slip - pt.slip) / pt.slip;
    s.has_flux = s.kind != EstimatorConfig::Kind::SogiFll;
    if (s.has_flux) {
      s.flux_error_pct = 100.0 * (sum_psi[e] / n - pt.psi_s) / pt.psi_s;
      s.flux_peak_error_pct = 100.0 * flux_peak[e] / pt.psi_s;
    }
    s.valid = valid[e];
    pt.scores.push_back(s);
  }
  return pt;
}

std::vector<EstimatorMapPoint> run_estimator_map(const EstimatorMapConfig& c) {
  check_config(c);
  std::vector<EstimatorMapPoint> out;
  for (double n : c.speeds_rpm)
    for (double t : c.loads) out.push_back(run_estimator_point(c, n, t));
  return out;
}

}  // namespace drivebench::core
