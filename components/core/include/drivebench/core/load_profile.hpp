#pragma once
// Scalar functions of time (speed references, load torques, road grades):
// constant, steps, ramps / piecewise-linear tables, sine, each followed by an
// optional slew-rate limiter. Moved here from scenario_player.hpp (which still
// includes it) so that the vehicle model can use profiles without a cycle.
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace drivebench::core {

struct CsvTable;

/// A scalar function of time. Units are whatever the owner says (SI).
struct ProfileSpec {
  enum class Kind { Constant, Steps, Ramps, Sine };
  Kind kind = Kind::Constant;
  double value = 0.0;                                ///< Constant
  std::vector<std::pair<double, double>> points;     ///< (t, value): Steps hold, Ramps interpolate linearly
  double offset = 0.0, amplitude = 0.0, frequency = 0.0, phase = 0.0;  ///< Sine: offset + A sin(2 pi f t + phase)
  double rate_limit = std::numeric_limits<double>::infinity();  ///< max |d value / dt|, units per second
};

class Profile {
 public:
  explicit Profile(ProfileSpec spec);  ///< throws std::invalid_argument (e.g. non-increasing times)
  void reset();
  /// Value at time t after the rate limiter; call with increasing t.
  double step(double t, double dt);
  /// The value without the rate limiter.
  double target(double t) const;
  const ProfileSpec& spec() const { return spec_; }

 private:
  ProfileSpec spec_;
  double last_ = 0.0;
  bool started_ = false;
};

/// Builds a Steps or Ramps (piecewise-linear) profile from two columns of a
/// parsed CSV table (e.g. "time_s", "torque_Nm"); values are multiplied by
/// `scale` (unit conversion at the edge, e.g. 1/3.6 for km/h -> m/s).
/// Throws std::invalid_argument naming the missing column or a bad kind.
ProfileSpec profile_from_table(const CsvTable& table, std::string_view time_column, std::string_view value_column,
                               ProfileSpec::Kind kind = ProfileSpec::Kind::Ramps, double scale = 1.0,
                               double rate_limit = std::numeric_limits<double>::infinity());

}  // namespace drivebench::core
