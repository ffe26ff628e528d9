#pragma once
// Run-time choice of the speed feedback, encoder or estimate, with
// bumpless transfer. An operator request (parameter controller.feedback) or a
// scenario's scheduled change is checked against what is available (no
// estimator, no valid or no recent estimate: refused with the reason); on a
// change the strategy presets its speed-loop integrator so that its command
// does not jump (DriveController::transfer_feedback). The node and `drivebench
// sim` share this class, so a scheduled change acts on the same step in both.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivebench/core/drive_controller.hpp"

namespace drivebench::core {

enum class SpeedFeedback : std::uint8_t { Encoder = 0, Estimator = 1 };

const char* feedback_name(SpeedFeedback f);
/// "encoder" / "estimator" (also the parameter values "0" / "1"); nothing otherwise.
std::optional<SpeedFeedback> parse_speed_feedback(const std::string& word);

/// A scenario's scheduled change: at simulated time t (s), switch to `to`.
struct FeedbackChange {
  double t = 0.0;
  SpeedFeedback to = SpeedFeedback::Encoder;
};

struct FeedbackSwitchConfig {
  SpeedFeedback initial = SpeedFeedback::Encoder;
  std::vector<FeedbackChange> schedule;  ///< times strictly increasing
  /// An estimate older than this (steps behind the measurement) is not
  /// switched to, >= 1 (the node passes the fault reaction's deadline).
  std::uint64_t max_estimate_age = 5000;
};

/// What the controller has at hand at this step.
struct FeedbackSources {
  double encoder_speed = 0.0;      ///< mech rad/s
  double estimate_speed = 0.0;     ///< mech rad/s, the estimate the controller would use
  bool estimator_present = false;  ///< an estimator runs in this deployment
  bool have_estimate = false;      ///< an estimate was received
  bool estimate_valid = false;     ///< the estimator reports lock (EstimatorOutput::valid)
  std::uint64_t estimate_age = 0;  ///< steps the estimate lags the measurement
};

struct FeedbackSwitchResult {
  ParameterResult answer;    ///< accepted (value 0 encoder / 1 estimator in force) or refused with the reason
  bool changed = false;      ///< the source changed (an event to publish)
  double jump = 0.0;         ///< new source - old source at the switch, mech rad/s
  std::string message;       ///< one line for the event (changed) or the refusal
};

class FeedbackSwitch {
 public:
  explicit FeedbackSwitch(FeedbackSwitchConfig config);  ///< throws std::invalid_argument (unsorted schedule, age 0)
  void reset();
  SpeedFeedback active() const { return active_; }
  /// The speed the strategy gets from the active source.
  double feedback(const FeedbackSources& now) const;
  /// Switch to `to` (between two steps). Refused with a reason when the
  /// estimate is not usable; on a change, controller.transfer_feedback(old, new).
  FeedbackSwitchResult request(SpeedFeedback to, const FeedbackSources& now, DriveController& controller);
  /// The next scheduled change due at time t (s), applied like request();
  /// nothing when none is due. A refused scheduled change is not retried.
  std::optional<FeedbackSwitchResult> step(double t, const FeedbackSources& now, DriveController& controller);

 private:
  FeedbackSwitchConfig config_;
  SpeedFeedback active_ = SpeedFeedback::Encoder;
  std::size_t next_ = 0;  ///< next scheduled change
};

}  // namespace drivebench::core
