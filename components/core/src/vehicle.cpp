#include "drivebench/core/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drivebench::core {

std::vector<std::string> validate(const VehicleParameters& p) {
  std::vector<std::string> errors;
  auto check = [&](const char* name, double v, bool ok, const char* rule) {
    if (!ok || !std::isfinite(v)) {
      std::ostringstream os;
      os << name << " must be a finite value " << rule << " (got " << v << ")";
      errors.push_back(os.str());
    }
  };
  check("mass", p.mass, p.mass > 0.0, "> 0");
  check("wheel_radius", p.wheel_radius, p.wheel_radius > 0.0, "> 0");
  check("rolling_resistance", p.rolling_resistance, p.rolling_resistance >= 0.0, ">= 0");
  check("drag_coefficient", p.drag_coefficient, p.drag_coefficient >= 0.0, ">= 0");
  check("frontal_area", p.frontal_area, p.frontal_area >= 0.0, ">= 0");
  check("air_density", p.air_density, p.air_density >= 0.0, ">= 0");
  check("gear_ratio", p.gear_ratio, p.gear_ratio > 0.0, "> 0");
  check("drivetrain_efficiency", p.drivetrain_efficiency,
        p.drivetrain_efficiency > 0.0 && p.drivetrain_efficiency <= 1.0, "in (0, 1]");
  check("gravity", p.gravity, p.gravity > 0.0, "> 0");
  check("headwind", p.headwind, true, "");
  check("rolling_speed_epsilon", p.rolling_speed_epsilon, p.rolling_speed_epsilon > 0.0, "> 0");
  return errors;
}

namespace {
VehicleParameters checked(VehicleParameters p) {
  const auto errors = validate(p);
  if (!errors.empty()) {
    std::string msg = "invalid vehicle parameters '" + p.name + "':";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
  return p;
}
}  // namespace

VehicleModel::VehicleModel(VehicleParameters params, RoadGrade grade)
    : p_(checked(std::move(params))), grade_(std::move(grade)), grade_profile_([&] {
        auto s = grade_.grade_percent;
        s.rate_limit = std::numeric_limits<double>::infinity();  // a road has no slew rate
        return s;
      }()) {}

double VehicleModel::grade_angle(double s, double t) const {
  const double percent = grade_profile_.target(grade_.axis == RoadGrade::Axis::Distance ? s : t);
  return std::atan(percent / 100.0);
}

RoadForces VehicleModel::road_forces(double v, double alpha) const {
  RoadForces f;
  const double va = v + p_.headwind;  // air speed relative to the car
  f.aerodynamic = 0.5 * p_.air_density * p_.drag_coefficient * p_.frontal_area * va * std::abs(va);
  // sgn(V) with a linear fade near rest: no rolling force at standstill, no chatter.
  const double sgn = std::clamp(v / p_.rolling_speed_epsilon, -1.0, 1.0);
  f.rolling = p_.rolling_resistance * p_.mass * p_.gravity * std::cos(alpha) * sgn;
  f.climbing = p_.mass * p_.gravity * std::sin(alpha);
  return f;
}

double VehicleModel::shaft_torque_from_wheel_force(double f, double v) const {
  const double ideal = f * p_.wheel_radius / p_.gear_ratio;
  // Motor delivers power when force and speed agree in sign (at rest: holding, count as motoring).
  return f * v >= 0.0 ? ideal / p_.drivetrain_efficiency : ideal * p_.drivetrain_efficiency;
}

double VehicleModel::wheel_force_from_shaft_torque(double te, double v) const {
  const double ideal = te * p_.gear_ratio / p_.wheel_radius;
  return te * v >= 0.0 ? ideal * p_.drivetrain_efficiency : ideal / p_.drivetrain_efficiency;
}

void VehicleModel::reset(double initial_speed) {
  v_ = initial_speed;
  s_ = 0.0;
}

VehicleModel::Output VehicleModel::step(const Input& in, double dt) {
  Output out;
  out.grade_angle = grade_angle(s_, in.t);
  out.forces = road_forces(v_, out.grade_angle);
  const double traction = wheel_force_from_shaft_torque(in.motor_torque, v_);
  out.acceleration = (traction - out.forces.total()) / (p_.rotating_mass_factor() * p_.mass);
  v_ += out.acceleration * dt;
  s_ += v_ * dt;
  out.speed = v_;
  out.distance = s_;
  out.motor_speed = motor_speed_from_vehicle(p_, v_);
  return out;
}

VehicleLoad::VehicleLoad(const VehicleLoadConfig& config) : cfg_(config), model_(config.vehicle, config.grade) {
  if (!(cfg_.motor_inertia >= 0.0) || !std::isfinite(cfg_.motor_inertia))
    throw std::invalid_argument("vehicle load motor_inertia must be a finite value >= 0");
  if (!(cfg_.acceleration_filter_time_constant > 0.0) || !std::isfinite(cfg_.acceleration_filter_time_constant))
    throw std::invalid_argument("vehicle load acceleration_filter_time_constant must be a finite value > 0");
}

void VehicleLoad::reset() {
  started_ = false;
  last_speed_ = 0.0;
  accel_filtered_ = 0.0;
  distance_ = 0.0;
}

VehicleLoad::Output VehicleLoad::step(const Input& in, double dt) {
  Output out;
  const auto& p = model_.parameters();
  const double v = vehicle_speed_from_motor(p, in.motor_speed);
  if (started_) {
    // Trapezoidal distance between the previous and the present speed sample.
    distance_ += 0.5 * (vehicle_speed_from_motor(p, last_speed_) + v) * dt;
    // Backward-difference derivative through a first-order low-pass (backward Euler):
    // a_f += (raw - a_f) dt / (tau + dt).
    const double raw = dt > 0.0 ? (in.motor_speed - last_speed_) / dt : 0.0;
    accel_filtered_ += (raw - accel_filtered_) * dt / (cfg_.acceleration_filter_time_constant + dt);
  }
  started_ = true;
  last_speed_ = in.motor_speed;

  out.vehicle_speed = v;
  out.distance = distance_;
  out.grade_angle = model_.grade_angle(distance_, in.t);
  out.forces = model_.road_forces(v, out.grade_angle);
  out.motor_acceleration = std::isnan(in.motor_acceleration) ? accel_filtered_ : in.motor_acceleration;

  double wheel_force = out.forces.total();
  if (cfg_.emulate_inertia) {
    const double a = vehicle_speed_from_motor(p, out.motor_acceleration);
    wheel_force += p.rotating_mass_factor() * p.mass * a;
  }
  // Efficiency acts on the whole wheel force (road + inertia): the car's drivetrain transmits both.
  const double total = model_.shaft_torque_from_wheel_force(wheel_force, v);
  out.road_torque = model_.shaft_torque_from_wheel_force(out.forces.total(), v);
  out.inertia_torque = cfg_.emulate_inertia ? total - out.road_torque - cfg_.motor_inertia * out.motor_acceleration : 0.0;
  out.load_torque = out.road_torque + out.inertia_torque;
  return out;
}

}  // namespace drivebench::core
