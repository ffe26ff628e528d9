#include "drivebench/core/fault_reaction.hpp"

#include <stdexcept>
#include <string>

namespace drivebench::core {

FaultReaction::FaultReaction(const FaultReactionConfig& config) : config_(config) {
  if (config_.estimate_timeout_steps < 1)
    throw std::invalid_argument("FaultReaction: estimate_timeout_steps must be >= 1 (got " + std::to_string(config_.estimate_timeout_steps) + ")");
  if (config_.measurement_timeout_steps < 1)
    throw std::invalid_argument("FaultReaction: measurement_timeout_steps must be >= 1 (got " +
                                std::to_string(config_.measurement_timeout_steps) + ")");
  reset();
}

void FaultReaction::reset() {
  started_ = false;
  first_seq_ = 0;
  plant_fault_ = false;
  estimate_lost_ = false;
  fallback_ = false;
  measurement_lost_ = false;
  measurement_reported_ = false;
  cleared_ = false;
  pending_ = FaultReactionEvent::None;
}

void FaultReaction::clear() {
  cleared_ = latched() || fallback_;
  estimate_lost_ = false;
  fallback_ = false;
  measurement_lost_ = false;
  measurement_reported_ = false;
}

FaultReactionOutput FaultReaction::step(const FaultReactionInput& in) {
  FaultReactionOutput out;
  if (!started_) {
    started_ = true;
    first_seq_ = in.seq;
  }
  // Age of the newest estimate; before the first one, counted from the first
  // step this controller saw (a restarted controller does not trip at once).
  const std::uint64_t since = in.have_estimate ? in.estimate_seq : first_seq_;
  out.estimate_age = in.seq > since ? in.seq - since : 0;

  // One event per step: the latch takes effect at once, but an event that
  // coincides with another is reported at the next step (a fault reset while
  // the estimate is still missing: Reset now, EstimateLost at the next step).
  out.event = pending_;
  pending_ = FaultReactionEvent::None;
  auto raise = [&](FaultReactionEvent e) { (out.event == FaultReactionEvent::None ? out.event : pending_) = e; };
  if (cleared_) {
    cleared_ = false;
    raise(FaultReactionEvent::Reset);
  }
  if (measurement_lost_ && !measurement_reported_) {
    measurement_reported_ = true;
    raise(FaultReactionEvent::MeasurementLost);
  }
  if (config_.estimator_feedback && !estimate_lost_ && !fallback_ &&
      out.estimate_age > static_cast<std::uint64_t>(config_.estimate_timeout_steps)) {
    if (config_.on_missing_estimate == FaultReactionConfig::OnMissingEstimate::Encoder) {
      fallback_ = true;
      raise(FaultReactionEvent::EstimateFallback);
    } else {
      estimate_lost_ = true;
      raise(FaultReactionEvent::EstimateLost);
    }
  }
  const bool plant_fault = in.plant_faults != 0;
  // One event per step: a plant transition coinciding with another event is reported at the next step.
  if (plant_fault != plant_fault_ && out.event == FaultReactionEvent::None) {
    plant_fault_ = plant_fault;
    out.event = plant_fault ? FaultReactionEvent::PlantFault : FaultReactionEvent::PlantFaultCleared;
  }
  out.run = !plant_fault && !estimate_lost_ && !measurement_lost_;
  out.use_estimate = config_.estimator_feedback && !fallback_;
  return out;
}

}  // namespace drivebench::core
