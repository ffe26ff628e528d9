#include "drivebench/config/config.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::config {

core::EstimatorConfig parse_estimator(const Node& n) {
  const auto type = n.choice("type", "sogi_fll", {"sogi_fll", "mesogi_fll", "mras"});
  const auto kind = type == "sogi_fll"     ? core::EstimatorConfig::Kind::SogiFll
                    : type == "mesogi_fll" ? core::EstimatorConfig::Kind::MesogiFll
                                           : core::EstimatorConfig::Kind::Mras;
  core::EstimatorConfig c;
  if (kind == core::EstimatorConfig::Kind::MesogiFll) c = core::EstimatorConfig::table_4_2();  // Table 4.2 defaults
  c.kind = kind;
  const auto phase = n.choice("phase", "a", {"a", "b", "c"});
  c.phase = phase[0] - 'a';
  c.k = n.number("k", c.k, Range::positive());
  c.gamma = n.number("gamma", c.gamma, Range::positive());
  c.omega_f = core::kTwoPi * n.number("dc_cutoff_hz", c.omega_f / core::kTwoPi, Range::positive());
  // One SOGI per harmonic runs every step: a bank beyond a dozen is no estimator the thesis knows.
  c.harmonics = n.int_list("harmonics", c.harmonics, 16);
  for (int h : c.harmonics)
    if (h < 2 || h > 50) n.fail("harmonics", "harmonic orders must be in [2, 50] (got " + std::to_string(h) + ")");
  c.fixed_slip = n.number("fixed_slip", c.fixed_slip, Range::between(0.0, 0.5));
  const auto slip_law = n.choice("slip_law", "fixed", {"fixed", "torque_flux"});
  c.slip_law = slip_law == "fixed" ? core::EstimatorConfig::SlipLaw::Fixed : core::EstimatorConfig::SlipLaw::TorqueFlux;
  c.f_min = n.number("f_min_hz", c.f_min, Range::positive());
  c.f_max = n.number("f_max_hz", c.f_max, Range::positive());
  c.f_init = n.number("f_init_hz", c.f_init, Range::positive());
  if (!(c.f_min < c.f_max)) n.fail("f_max_hz", "must be greater than f_min_hz");
  c.min_amplitude = n.number("min_amplitude", c.min_amplitude, Range::non_negative());
  const auto dir = n.choice("direction", "signals", {"signals", "reference"});
  c.direction = dir == "signals" ? core::EstimatorConfig::Direction::FromSignals : core::EstimatorConfig::Direction::FromReference;
  // MESOGI-FLL / MRAS extras (flux, torque, slip, adaptation, direction detector).
  c.flux_k = n.number("flux_k", c.flux_k, Range::positive());
  c.torque_filter_tau = n.number("torque_filter_tau", c.torque_filter_tau, Range::non_negative());
  c.mras_kp = n.number("mras_kp", c.mras_kp, Range::non_negative());
  c.mras_ki = n.number("mras_ki", c.mras_ki, Range::non_negative());
  c.direction_tau = n.number("direction_tau", c.direction_tau, Range::positive());
  // MESOGI-FLL fast path for closed-loop sensorless use (0 = thesis estimate only).
  c.speed_blend_tau = n.number("speed_blend_tau", c.speed_blend_tau, Range::non_negative());
  c.fast_speed_tau = n.number("fast_speed_tau", c.fast_speed_tau, Range::non_negative());
  c.fast_prefilter_tau = n.number("fast_prefilter_tau", c.fast_prefilter_tau, Range::non_negative());
  c.fast_flux_dc_rejection = core::kTwoPi * n.number("fast_dc_rejection_hz", c.fast_flux_dc_rejection / core::kTwoPi, Range::non_negative());
  c.speed_blend_gate = n.number("speed_blend_gate", c.speed_blend_gate, Range::non_negative());
  // MESOGI-FLL: current/voltage offset rejection before the flux and torque (0 = off).
  c.offset_rejection = core::kTwoPi * n.number("offset_rejection_hz", c.offset_rejection / core::kTwoPi, Range::non_negative());
  c.offset_calibration_time = n.number("offset_calibration_time", c.offset_calibration_time, Range::non_negative());
  c.voltage_vectors = n.boolean("voltage_vectors", c.voltage_vectors);
  c.dc_cutoff_ratio = n.number("dc_cutoff_ratio", c.dc_cutoff_ratio, Range::non_negative());
  n.finish();
  return c;
}

}  // namespace drivebench::config
