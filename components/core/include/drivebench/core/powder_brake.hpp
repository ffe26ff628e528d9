#pragma once
// Magnetic powder brake with its torque control unit (the bench load).
// It can only oppose rotation: |T| <= min(|demand|, max_torque); the torque
// control unit follows the demanded magnitude with a first-order lag
// (discretised exactly for a demand held over the sub-step: a += (1 - e^{-h/tau}) (target - a)).
// At standstill it acts like static friction: it holds the shaft against any
// drive torque up to the available magnitude, and never drives the shaft.
// Sign convention: a positive load torque opposes positive speed.
namespace drivebench::core {

class PowderBrake {
 public:
  /// Throws std::invalid_argument for max_torque < 0 or time_constant < 0 (or non-finite).
  PowderBrake(double max_torque, double time_constant);
  void reset() { magnitude_ = 0.0; }
  /// Advances the lag by h with the demand (its sign is ignored) held.
  void update(double demand, double h);
  double magnitude() const { return magnitude_; }
  /// The braking torque when the shaft turns at omega (rad/s), given the net
  /// drive torque on the shaft (Te minus friction) for the standstill case.
  double torque(double omega, double drive_torque) const;
  /// True when the brake holds the shaft: at standstill with |drive| <= magnitude.
  bool holds(double omega, double drive_torque) const;

 private:
  double max_torque_;
  double time_constant_;
  double magnitude_ = 0.0;
  double cached_h_ = -1.0, cached_gain_ = 0.0;
};

}  // namespace drivebench::core
