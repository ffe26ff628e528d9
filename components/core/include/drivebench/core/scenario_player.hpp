#pragma once
// Plays a scenario's speed reference and load torque over time (the role of
// the thesis' reference generator and powder-brake torque control unit).
#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace drivebench::core {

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

 private:
  ProfileSpec spec_;
  double last_ = 0.0;
  bool started_ = false;
};

struct ScenarioPlayerConfig {
  ProfileSpec speed_reference;   ///< mech rad/s
  ProfileSpec load_torque;       ///< N m
};

struct ScenarioInput {
  double t = 0.0;                ///< s, simulated time of the step
  double speed_measured = 0.0;   ///< mech rad/s
};

struct ScenarioOutput {
  double speed_reference = 0.0;  ///< mech rad/s
  double load_torque = 0.0;      ///< N m
};

class ScenarioPlayer {
 public:
  explicit ScenarioPlayer(const ScenarioPlayerConfig& config);
  void reset();
  ScenarioOutput step(const ScenarioInput& in, double dt);

 private:
  Profile speed_;
  Profile load_;
};

}  // namespace drivebench::core
