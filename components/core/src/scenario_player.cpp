#include "drivebench/core/scenario_player.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drivebench::core {

namespace {
// The drive cycle becomes a piecewise-linear (Ramps) profile in motor rad/s,
// shifted to the scenario's start time, so it shares the Profile rate limiter.
ProfileSpec speed_spec(const ScenarioPlayerConfig& c) {
  if (c.speed_source == ScenarioPlayerConfig::SpeedSource::Profile) return c.speed_reference;
  if (!c.drive_cycle) throw std::invalid_argument("scenario speed_source is DriveCycle but no drive_cycle is set");
  const auto errors = validate(c.vehicle.vehicle);
  if (!errors.empty()) throw std::invalid_argument("scenario vehicle: " + errors.front());
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Ramps;
  s.rate_limit = c.speed_reference.rate_limit;
  for (const auto& [t, v] : c.drive_cycle->knots())
    s.points.emplace_back(t + c.drive_cycle_start, motor_speed_from_vehicle(c.vehicle.vehicle, v));
  return s;
}
}  // namespace

ScenarioPlayer::ScenarioPlayer(const ScenarioPlayerConfig& config)
    : cfg_(config), speed_(speed_spec(config)), load_(config.load_torque), load_speed_(config.load_speed) {
  if (cfg_.load_source == ScenarioPlayerConfig::LoadSource::Vehicle)
    vehicle_ = std::make_unique<VehicleLoad>(cfg_.vehicle);
}

void ScenarioPlayer::reset() {
  speed_.reset();
  load_.reset();
  load_speed_.reset();
  if (vehicle_) vehicle_->reset();
}

ScenarioOutput ScenarioPlayer::step(const ScenarioInput& in, double dt) {
  ScenarioOutput out;
  out.speed_reference = speed_.step(in.t, dt);
  const bool cycle = cfg_.speed_source == ScenarioPlayerConfig::SpeedSource::DriveCycle;
  if (cycle) out.vehicle_speed_reference = vehicle_speed_from_motor(cfg_.vehicle.vehicle, out.speed_reference);
  if (vehicle_) {
    VehicleLoad::Input vin;
    vin.t = in.t;
    vin.motor_speed = in.speed_measured;
    if (cycle && cfg_.inertia_from_reference)
      vin.motor_acceleration =
          motor_speed_from_vehicle(cfg_.vehicle.vehicle, cfg_.drive_cycle->acceleration(in.t - cfg_.drive_cycle_start));
    const auto v = vehicle_->step(vin, dt);
    out.load_torque = v.load_torque;
    out.vehicle_speed = v.vehicle_speed;
    out.vehicle_distance = v.distance;
    out.road_grade = v.grade_angle;
  } else {
    out.load_torque = load_.step(in.t, dt);
  }
  if (cfg_.dynamometer) out.load_speed = load_speed_.step(in.t, dt);
  return out;
}

// ---------------------------------------------------------------------------

ScenarioReport::ScenarioReport(ScenarioReportConfig config) : cfg_(config) {
  if (!(cfg_.wheel_radius > 0.0) || !(cfg_.gear_ratio > 0.0) || !(cfg_.tracking_band >= 0.0))
    throw std::invalid_argument("scenario report needs wheel_radius > 0, gear_ratio > 0, tracking_band >= 0");
}

void ScenarioReport::reset() {
  acc_ = {};
  err_sq_time_ = 0.0;
  have_last_ = false;
  last_dt_ = 0.0;
}

void ScenarioReport::integrate(const ScenarioSample& s, double dt, ScenarioSummary& acc) const {
  constexpr double kJoulePerWh = 3600.0;
  acc.duration += dt;
  acc.distance += std::abs(s.speed) * cfg_.wheel_radius / cfg_.gear_ratio * dt;  // reversing still covers ground
  acc.energy_drawn_wh += std::max(s.power, 0.0) * dt / kJoulePerWh;
  acc.energy_regenerated_wh += std::max(-s.power, 0.0) * dt / kJoulePerWh;
  if (std::abs(s.speed_reference - s.speed) > cfg_.tracking_band) acc.time_outside_band += dt;
}

void ScenarioReport::add(const ScenarioSample& s) {
  if (have_last_) {
    const double dt = s.t - last_.t;
    if (!(dt >= 0.0)) throw std::invalid_argument("scenario report: sample times must not decrease");
    integrate(last_, dt, acc_);
    const double e = last_.speed_reference - last_.speed;
    err_sq_time_ += e * e * dt;
    last_dt_ = dt;
  }
  // Peaks do not depend on the hold interval.
  acc_.peak_torque = std::max(acc_.peak_torque, std::abs(s.torque));
  acc_.peak_power_drawn = std::max(acc_.peak_power_drawn, s.power);
  acc_.peak_power_regenerated = std::max(acc_.peak_power_regenerated, -s.power);
  acc_.max_speed_error = std::max(acc_.max_speed_error, std::abs(s.speed_reference - s.speed));
  ++acc_.samples;
  last_ = s;
  have_last_ = true;
}

ScenarioSummary ScenarioReport::summary() const {
  ScenarioSummary out = acc_;
  double err_sq = err_sq_time_;
  if (have_last_) {
    integrate(last_, last_dt_, out);
    const double e = last_.speed_reference - last_.speed;
    err_sq += e * e * last_dt_;
  }
  out.net_energy_wh = out.energy_drawn_wh - out.energy_regenerated_wh;
  const double km = out.distance / 1000.0;
  out.drawn_wh_per_km = km > 0.0 ? out.energy_drawn_wh / km : 0.0;
  out.net_wh_per_km = km > 0.0 ? out.net_energy_wh / km : 0.0;
  out.rms_speed_error = out.duration > 0.0 ? std::sqrt(err_sq / out.duration) : 0.0;
  return out;
}

}  // namespace drivebench::core
