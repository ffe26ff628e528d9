#pragma once
// Vehicle speed-versus-time drive cycles: the NEDC of the thesis (section
// 4.4.1) generated from its segment list, and custom cycles from tables.
// Speeds are m/s inside; km/h only in the constructors' arguments (edges).
#include <string>
#include <utility>
#include <vector>

namespace drivebench::core {

struct CsvTable;
struct VehicleParameters;

/// One segment: `duration` s, linear from `v_start_kmh` to `v_end_kmh`
/// (equal for a cruise or an idle).
struct DriveCycleSegment {
  double duration = 0.0;
  double v_start_kmh = 0.0;
  double v_end_kmh = 0.0;
};

class DriveCycle {
 public:
  /// Throws std::invalid_argument for a non-positive duration, a negative
  /// speed, or a segment that does not start where the previous one ended.
  static DriveCycle from_segments(std::string name, const std::vector<DriveCycleSegment>& segments);
  /// Piecewise-linear cycle through (time s, speed km/h) points; times strictly
  /// increasing, speeds >= 0; at least two points.
  static DriveCycle from_table(std::string name, const std::vector<std::pair<double, double>>& points_kmh);
  /// Same from a parsed CSV table (columns default to "time_s", "speed_kmh").
  static DriveCycle from_csv(std::string name, const CsvTable& table, const std::string& time_column = "time_s",
                             const std::string& speed_column = "speed_kmh");

  static const std::vector<DriveCycleSegment>& ece15_segments();  ///< 195 s urban cycle
  static const std::vector<DriveCycleSegment>& eudc_segments();   ///< 400 s extra-urban cycle
  static DriveCycle ece15();
  static DriveCycle eudc();
  /// 4 x ECE-15 + EUDC, 1180 s.
  static DriveCycle nedc();

  const std::string& name() const { return name_; }
  double duration() const { return knots_.back().first - knots_.front().first; }
  double start_time() const { return knots_.front().first; }
  /// Speed (m/s) at time t by linear interpolation; the first/last value holds outside.
  double speed(double t) const;
  /// dV/dt (m/s^2) of the piece containing t (right-continuous at knots); 0 outside.
  double acceleration(double t) const;
  /// Distance (m) covered from the start to t (exact integral of the linear pieces).
  double distance_at(double t) const;
  double distance() const { return distance_at(knots_.back().first); }
  /// Mean speed over the total time, idling included (the usual "33.6 km/h" of NEDC), m/s.
  double mean_speed() const { return distance() / duration(); }
  /// Mean speed over the time spent moving (V > 0), m/s.
  double mean_running_speed() const;
  double max_speed() const;
  /// Time spent at standstill, s.
  double idle_time() const;

  /// Multiplies every speed by `factor` (> 0); times unchanged.
  DriveCycle scaled(double factor) const;
  /// Scales so that the maximum speed becomes `v_max` (m/s).
  DriveCycle scaled_to_max_speed(double v_max) const;
  /// Scales so that the cycle's maximum maps to the motor speed `omega_max`
  /// (mechanical rad/s, e.g. MotorParameters::rated_speed) through R and gr.
  DriveCycle scaled_to_motor_speed(const VehicleParameters& vehicle, double omega_max) const;

  /// Knots (t s, V m/s); a pure cruise segment adds one knot at its end.
  const std::vector<std::pair<double, double>>& knots() const { return knots_; }

 private:
  DriveCycle(std::string name, std::vector<std::pair<double, double>> knots);
  std::size_t piece(double t) const;  ///< index i with knots_[i].t <= t < knots_[i+1].t
  std::string name_;
  std::vector<std::pair<double, double>> knots_;
  std::vector<double> cumulative_;  ///< distance at each knot, m
};

}  // namespace drivebench::core
