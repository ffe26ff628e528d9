#pragma once
// Plays a scenario's speed reference and load torque over time (the role of
// the thesis' reference generator and powder-brake torque control unit).
//
// Speed reference: a Profile (default) or a drive cycle (vehicle km/h ->
// motor rad/s through R and gr of `vehicle.vehicle`).
// Load: a Profile (default) or the vehicle model driven by the measured speed.
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "drivebench/core/drive_cycle.hpp"
#include "drivebench/core/load_profile.hpp"  // ProfileSpec, Profile
#include "drivebench/core/vehicle.hpp"

namespace drivebench::core {

struct ScenarioPlayerConfig {
  ProfileSpec speed_reference;   ///< mech rad/s
  ProfileSpec load_torque;       ///< N m

  enum class SpeedSource { Profile, DriveCycle };
  enum class LoadSource { Profile, Vehicle };
  SpeedSource speed_source = SpeedSource::Profile;
  LoadSource load_source = LoadSource::Profile;
  /// Vehicle speed cycle (already scaled as wanted), used when speed_source == DriveCycle.
  /// The reference is the cycle's speed converted with vehicle.vehicle's R and gr, and it
  /// passes through speed_reference.rate_limit.
  std::shared_ptr<const DriveCycle> drive_cycle;
  double drive_cycle_start = 0.0;  ///< s, scenario time at which the cycle's t = 0 is played
  /// Vehicle used for the drive-cycle conversion and, when load_source == Vehicle, as the load.
  VehicleLoadConfig vehicle;
  /// With load_source == Vehicle and inertia emulation on: take dOmega/dt from the
  /// drive cycle's reference acceleration (noise free) instead of differentiating
  /// the measured speed. Only meaningful with speed_source == DriveCycle.
  bool inertia_from_reference = false;
  /// Dynamometer (plant.mechanics.imposed_speed): the load generator demands
  /// this shaft speed (load.speed_rpm, mech rad/s) instead of a torque, as a
  /// bench dyno controller would.
  bool dynamometer = false;
  ProfileSpec load_speed;        ///< mech rad/s, used when dynamometer
};

struct ScenarioInput {
  double t = 0.0;                ///< s, simulated time of the step
  double speed_measured = 0.0;   ///< mech rad/s
};

struct ScenarioOutput {
  double speed_reference = 0.0;  ///< mech rad/s
  double load_torque = 0.0;      ///< N m (positive opposes positive speed)
  double load_speed = 0.0;       ///< mech rad/s demanded of the dynamometer (0 unless dynamometer)
  // Vehicle quantities (zero unless a drive cycle or the vehicle load is used).
  double vehicle_speed_reference = 0.0;  ///< m/s, from the drive cycle
  double vehicle_speed = 0.0;            ///< m/s, from the measured speed (vehicle load)
  double vehicle_distance = 0.0;         ///< m, integrated from the measured speed (vehicle load)
  double road_grade = 0.0;               ///< rad (vehicle load)
};

class ScenarioPlayer {
 public:
  /// Throws std::invalid_argument (bad profile, missing drive cycle, bad vehicle).
  explicit ScenarioPlayer(const ScenarioPlayerConfig& config);
  void reset();
  ScenarioOutput step(const ScenarioInput& in, double dt);

 private:
  ScenarioPlayerConfig cfg_;
  Profile speed_;
  Profile load_;
  Profile load_speed_;
  std::unique_ptr<VehicleLoad> vehicle_;
};

/// Figures of merit of a run, accumulated step by step (plain core class: the
/// simulator, the logger or an offline replay feed it).
struct ScenarioReportConfig {
  double wheel_radius = 0.23;  ///< m, distance = integral(Omega R / gr)
  double gear_ratio = 2.0;
  double tracking_band = 10.0; ///< rad/s: |speed_ref - speed| above this counts as "outside the band"
};

struct ScenarioSample {
  double t = 0.0;                ///< s
  double speed_reference = 0.0;  ///< mech rad/s
  double speed = 0.0;            ///< mech rad/s (measured or true)
  double torque = 0.0;           ///< N m at the shaft (electromagnetic or load, as the caller decides)
  double power = 0.0;            ///< W, positive drawn (motoring), negative regenerated
};

struct ScenarioSummary {
  double duration = 0.0;              ///< s covered by the samples
  double distance = 0.0;              ///< m
  double energy_drawn_wh = 0.0;       ///< Wh, integral of max(P, 0)
  double energy_regenerated_wh = 0.0; ///< Wh, integral of max(-P, 0) (a positive number)
  double net_energy_wh = 0.0;         ///< drawn - regenerated
  double drawn_wh_per_km = 0.0;       ///< 0 when distance is 0
  double net_wh_per_km = 0.0;
  double peak_torque = 0.0;           ///< N m, max |torque|
  double peak_power_drawn = 0.0;      ///< W, max P
  double peak_power_regenerated = 0.0;///< W, max -P (positive)
  double time_outside_band = 0.0;     ///< s
  double max_speed_error = 0.0;       ///< rad/s, max |ref - speed|
  double rms_speed_error = 0.0;       ///< rad/s
  std::size_t samples = 0;
};

class ScenarioReport {
 public:
  explicit ScenarioReport(ScenarioReportConfig config = {});  ///< throws std::invalid_argument
  void reset();
  /// Adds one sample. Zero-order hold: the sample's values are taken to hold from
  /// its time to the next sample's, so a sample's weight is known only when the
  /// next arrives; the last sample's interval is taken equal to the previous one
  /// (or 0 for a lone sample). Times must not decrease (std::invalid_argument).
  void add(const ScenarioSample& s);
  ScenarioSummary summary() const;

 private:
  void integrate(const ScenarioSample& s, double dt, ScenarioSummary& acc) const;
  ScenarioReportConfig cfg_;
  ScenarioSummary acc_;       ///< integrals of all samples whose interval is known
  double err_sq_time_ = 0.0;  ///< integral of error^2 (for the RMS)
  bool have_last_ = false;
  ScenarioSample last_;
  double last_dt_ = 0.0;
};

}  // namespace drivebench::core
