#pragma once
// Longitudinal vehicle dynamics of the thesis' EV (section 2.4, Table A.2) and
// the vehicle as a load source for the bench.
//
// Motion equation (THESIS-NOTES; eq. 2.36/2.38 are printed wrong):
//   delta m dV/dt = F_traction - (F_ad + F_rr + F_hc),  delta = 1.04 + 0.0025 gr^2
//   F_rr = Kr m g cos(alpha) sgn(V),  F_hc = m g sin(alpha),
//   F_ad = 1/2 rho Cd A (V + V_headwind) |V + V_headwind|
// The motor drives the wheels through a gear of ratio gr (wheel speed = motor
// speed / gr) with efficiency eta: shaft torque = F R / gr / eta when the
// motor delivers power, F R / gr * eta when the wheels drive it (eq. 2.39).
#include <limits>
#include <string>
#include <vector>

#include "drivebench/core/load_profile.hpp"

namespace drivebench::core {

struct VehicleParameters {
  std::string name = "thesis-80kg";
  double mass = 80.0;                  ///< m, kg
  double wheel_radius = 0.23;          ///< R, m
  double rolling_resistance = 0.015;   ///< Kr, dimensionless
  double drag_coefficient = 0.2;       ///< Cd, dimensionless
  double frontal_area = 0.6;           ///< A, m^2
  double air_density = 1.2;            ///< rho, kg/m^3
  double gear_ratio = 2.0;             ///< gr = motor speed / wheel speed
  double drivetrain_efficiency = 0.95; ///< eta in (0, 1]
  double gravity = 9.81;               ///< g, m/s^2
  double headwind = 0.0;               ///< m/s, wind speed against the direction of travel
  /// m/s: below this |V| rolling resistance fades linearly to zero, so that a
  /// car at rest feels no rolling force and the sign change is not a chatter source.
  double rolling_speed_epsilon = 0.05;

  /// delta = 1.04 + 0.0025 gr^2 (eq. 2.36 read as a dimensionless factor).
  double rotating_mass_factor() const { return 1.04 + 0.0025 * gear_ratio * gear_ratio; }
  /// Inertia of the whole car seen at the motor shaft, delta m R^2 / gr^2 (kg m^2).
  double equivalent_inertia() const {
    return rotating_mass_factor() * mass * wheel_radius * wheel_radius / (gear_ratio * gear_ratio);
  }
};

/// Human-readable problems ("mass must be a finite value > 0 (got -1)"); empty when valid.
std::vector<std::string> validate(const VehicleParameters& p);

/// Vehicle speed (m/s) from the motor's mechanical speed (rad/s): V = Omega R / gr.
inline double vehicle_speed_from_motor(const VehicleParameters& p, double omega_m) {
  return omega_m * p.wheel_radius / p.gear_ratio;
}
/// Motor mechanical speed (rad/s) from the vehicle speed (m/s): Omega = V gr / R.
inline double motor_speed_from_vehicle(const VehicleParameters& p, double v) {
  return v * p.gear_ratio / p.wheel_radius;
}
inline constexpr double kmh_to_m_s(double kmh) { return kmh / 3.6; }
inline constexpr double m_s_to_kmh(double v) { return v * 3.6; }

/// Road resistance forces at the wheel, N, positive opposing forward motion.
struct RoadForces {
  double aerodynamic = 0.0;  ///< F_ad
  double rolling = 0.0;      ///< F_rr
  double climbing = 0.0;     ///< F_hc (negative downhill)
  double total() const { return aerodynamic + rolling + climbing; }
};

/// Road grade as a function of travelled distance or of time. Values are in
/// PERCENT (rise/run x 100, the road-sign convention); the angle is atan(%/100).
/// `grade_percent` is a ProfileSpec whose abscissa is the distance (m) or the
/// time (s); its rate limit is ignored. Default: flat road.
struct RoadGrade {
  enum class Axis { Distance, Time };
  Axis axis = Axis::Distance;
  ProfileSpec grade_percent;  ///< default Constant 0
};

/// Stateless physics plus a free-running longitudinal state (for a vehicle
/// driven by a torque, e.g. in tests or a pure-vehicle simulation).
class VehicleModel {
 public:
  /// Throws std::invalid_argument listing validate()'s problems, or a bad grade table.
  explicit VehicleModel(VehicleParameters params, RoadGrade grade = {});

  const VehicleParameters& parameters() const { return p_; }

  /// Road-grade angle alpha (rad) at distance `s` (m) and time `t` (s).
  double grade_angle(double s, double t) const;
  RoadForces road_forces(double v, double alpha) const;
  /// Motor shaft torque (N m) that delivers wheel force `f` (N) at vehicle speed `v`:
  /// divided by eta when the motor delivers power (f v >= 0), multiplied when it absorbs it.
  double shaft_torque_from_wheel_force(double f, double v) const;
  /// Wheel force (N) produced by motor shaft torque `te` (N m) at speed `v` (inverse of the above).
  double wheel_force_from_shaft_torque(double te, double v) const;
  /// Steady-state load torque at the motor shaft, eq. 2.39 with efficiency.
  double steady_shaft_load(double v, double alpha = 0.0) const {
    return shaft_torque_from_wheel_force(road_forces(v, alpha).total(), v);
  }

  // --- free-running state -------------------------------------------------
  struct Input {
    double t = 0.0;             ///< s
    double motor_torque = 0.0;  ///< N m at the motor shaft, positive drives forward
  };
  struct Output {
    double speed = 0.0;          ///< V, m/s
    double acceleration = 0.0;   ///< dV/dt, m/s^2
    double distance = 0.0;       ///< m
    double motor_speed = 0.0;    ///< rad/s
    RoadForces forces;
    double grade_angle = 0.0;    ///< rad
  };
  void reset(double initial_speed = 0.0);
  /// Semi-implicit Euler: the acceleration is evaluated at the speed at the start
  /// of the step, the distance advances with the updated speed.
  Output step(const Input& in, double dt);
  double speed() const { return v_; }
  double distance() const { return s_; }

 private:
  VehicleParameters p_;
  RoadGrade grade_;
  Profile grade_profile_;
  double v_ = 0.0;
  double s_ = 0.0;
};

/// The vehicle as the bench's load: the motor is rigidly coupled to the car
/// (V = Omega R / gr) and the load generator applies the torque the car's road
/// resistance would apply.
///
/// Inertia emulation (optional): the car's inertia at the shaft is
/// J_veh = delta m R^2/gr^2 (about 1.11 kg m^2 for Table A.2, ~480 times the
/// motor's J). For the bench motor to accelerate like the car, the load must add
///   T_inertia = shaft(delta m a) - J_motor dOmega/dt,  a = dOmega/dt R / gr,
/// i.e. roughly (J_veh/eta - J_motor) dOmega/dt: the motor's own J is physically
/// there, so only the difference is emulated. dOmega/dt is either given by the
/// caller (e.g. the drive cycle's reference acceleration, noise free and causal
/// to use) or differentiated from the measured speed through a first-order
/// filter (tau). A measured-acceleration load is positive feedback on the
/// apparent inertia: with a filter tau and a control period dt the loop
/// behaves like an explicit step of rate (1 + J_extra/J_motor)/tau, so tau must
/// be well above (1 + J_extra/J_motor) dt / 2 (~25 ms at 10 kHz); 0.1 s default.
struct VehicleLoadConfig {
  VehicleParameters vehicle;
  RoadGrade grade;
  bool emulate_inertia = false;
  double motor_inertia = 0.0023;                 ///< kg m^2, the bench motor's own J (subtracted)
  double acceleration_filter_time_constant = 0.1;///< s, tau of the measured-speed derivative filter
};

class VehicleLoad {
 public:
  struct Input {
    double t = 0.0;                ///< s
    double motor_speed = 0.0;      ///< measured mechanical rad/s
    /// rad/s^2 supplied by the caller; NaN (default) = differentiate motor_speed.
    double motor_acceleration = std::numeric_limits<double>::quiet_NaN();
  };
  struct Output {
    double load_torque = 0.0;     ///< N m at the shaft, positive opposes positive speed (signed: ideal load)
    double road_torque = 0.0;     ///< part of load_torque due to road forces, N m
    double inertia_torque = 0.0;  ///< part of load_torque due to inertia emulation, N m
    double vehicle_speed = 0.0;   ///< m/s
    double distance = 0.0;        ///< m
    double grade_angle = 0.0;     ///< rad
    double motor_acceleration = 0.0;  ///< rad/s^2 used for the inertia term
    RoadForces forces;
  };
  explicit VehicleLoad(const VehicleLoadConfig& config);  ///< throws std::invalid_argument
  void reset();
  Output step(const Input& in, double dt);
  const VehicleModel& model() const { return model_; }

 private:
  VehicleLoadConfig cfg_;
  VehicleModel model_;
  bool started_ = false;
  double last_speed_ = 0.0;
  double accel_filtered_ = 0.0;
  double distance_ = 0.0;
};

}  // namespace drivebench::core
