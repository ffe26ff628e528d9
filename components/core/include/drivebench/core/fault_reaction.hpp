#pragma once
// The controller's fault reaction: when may the strategy drive the
// inverter, and from which speed feedback. One step per measurement; the node
// publishes the events it returns. No clock here: a missing measurement is
// detected by the node (wall time) and reported through measurement_lost().
#include <cstdint>

namespace drivebench::core {

struct FaultReactionConfig {
  enum class OnMissingEstimate : std::uint8_t { Disable = 0, Encoder = 1 };
  /// The strategy runs on the estimate (sensorless); false: encoder, the
  /// estimate is not watched.
  bool estimator_feedback = false;
  /// Steps a measurement may be newer than the newest estimate before the
  /// estimate counts as missing (real time), >= 1.
  int estimate_timeout_steps = 5000;
  OnMissingEstimate on_missing_estimate = OnMissingEstimate::Disable;
  /// Control periods of wall time without a measurement before the controller
  /// disables the inverter (real time; applied by the node), >= 1.
  int measurement_timeout_steps = 5000;
};

/// What changed at this step (at most one per step, the node publishes it).
enum class FaultReactionEvent : std::uint8_t {
  None = 0,
  PlantFault,          ///< the plant reports latched faults: strategy held at rest, inverter disabled
  PlantFaultCleared,   ///< the plant's faults were reset: the strategy starts again from rest
  EstimateLost,        ///< sensorless, estimate missing: inverter disabled (latched)
  EstimateFallback,    ///< sensorless, estimate missing: switched to encoder feedback (latched)
  MeasurementLost,     ///< reported by the node: inverter disabled (latched)
  Reset,               ///< the controller's latched faults were cleared by a fault reset
};

struct FaultReactionInput {
  std::uint64_t seq = 0;             ///< measurement step k
  std::uint32_t plant_faults = 0;    ///< latched plant fault bits in measurement k
  bool have_estimate = false;        ///< an estimate was ever received
  std::uint64_t estimate_seq = 0;    ///< seq of the newest estimate received
};

struct FaultReactionOutput {
  bool run = true;            ///< the strategy may drive the inverter (else ControllerInput::run = false)
  bool use_estimate = false;  ///< speed feedback from the estimate (else the encoder)
  FaultReactionEvent event = FaultReactionEvent::None;
  std::uint64_t estimate_age = 0;  ///< steps since the newest estimate (since the first step while none came)
};

/// Latched controller faults (missing estimate with Disable, missing
/// measurement) hold the inverter disabled until clear(); a plant fault holds
/// it only while the plant reports it, since the plant latches it itself.
class FaultReaction {
 public:
  explicit FaultReaction(const FaultReactionConfig& config);  ///< throws std::invalid_argument for an invalid config
  void reset();
  FaultReactionOutput step(const FaultReactionInput& in);
  /// The node saw no measurement for measurement_timeout_steps periods.
  void measurement_lost() { measurement_lost_ = true; }
  /// Fault reset (parameter controller.fault_reset): clears the latched
  /// faults; the next step re-detects whatever is still missing.
  void clear();
  /// Run-time feedback switch (FeedbackSwitch): the estimate is watched, and
  /// fallen back from, only while it is the selected feedback. Selecting a
  /// source ends an encoder fallback (the switch checked the estimate first).
  void select_feedback(bool estimator) {
    config_.estimator_feedback = estimator;
    fallback_ = false;
  }
  bool latched() const { return estimate_lost_ || measurement_lost_; }
  bool on_encoder_fallback() const { return fallback_; }
  const FaultReactionConfig& config() const { return config_; }

 private:
  FaultReactionConfig config_;
  bool started_ = false;
  std::uint64_t first_seq_ = 0;
  bool plant_fault_ = false;
  bool estimate_lost_ = false;
  bool fallback_ = false;
  bool measurement_lost_ = false;
  bool measurement_reported_ = false;
  bool cleared_ = false;
  FaultReactionEvent pending_ = FaultReactionEvent::None;  ///< raised in a step that already had an event
};

}  // namespace drivebench::core
