#pragma once
// An operator's speed set-point, as on the bench's control desk (drivebench
// ref, the dashboard): once given, it replaces the scenario's speed reference
// from the next step on. The reference moves from the one in force towards it
// at the operator's ramp rate, in simulated time (so a lockstep run ramps the
// same at any speed), and holds it. The scenario player keeps playing the load.

namespace drivebench::core {

class OperatorSpeedReference {
 public:
  void reset() { *this = OperatorSpeedReference{}; }
  /// The set-point, mech rad/s (finite; std::invalid_argument otherwise). It
  /// ramps at the rate last given to set_ramp().
  void set_speed(double speed);
  /// Ramp rate for the next set-point, mech rad/s^2 (>= 0, 0: a step). A ramp in
  /// progress keeps its own, so a set-point refused after its rate was accepted
  /// changes nothing.
  void set_ramp(double rate);
  bool active() const { return active_; }
  double speed() const { return target_; }
  double next_ramp() const { return next_ramp_; }
  /// The speed reference of this step: `scenario` (the player's) until a
  /// set-point was given, then the operator's ramp from the last reference.
  double step(double scenario, double dt);

 private:
  bool active_ = false;
  double target_ = 0.0;       ///< mech rad/s
  double ramp_ = 0.0;         ///< mech rad/s^2 of the set-point in force
  double next_ramp_ = 0.0;    ///< mech rad/s^2 for the next set-point
  double in_force_ = 0.0;     ///< last reference returned, mech rad/s
};

}  // namespace drivebench::core
