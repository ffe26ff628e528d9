#include "drivebench/core/feedback_switch.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

const char* feedback_name(SpeedFeedback f) { return f == SpeedFeedback::Estimator ? "estimator" : "encoder"; }

std::optional<SpeedFeedback> parse_speed_feedback(const std::string& word) {
  if (word == "encoder" || word == "0") return SpeedFeedback::Encoder;
  if (word == "estimator" || word == "1") return SpeedFeedback::Estimator;
  return std::nullopt;
}

FeedbackSwitch::FeedbackSwitch(FeedbackSwitchConfig config) : config_(std::move(config)) {
  if (config_.max_estimate_age < 1) throw std::invalid_argument("FeedbackSwitch: max_estimate_age must be >= 1");
  for (std::size_t i = 0; i < config_.schedule.size(); ++i) {
    if (!std::isfinite(config_.schedule[i].t) || config_.schedule[i].t < 0.0)
      throw std::invalid_argument("FeedbackSwitch: schedule[" + std::to_string(i) + "].t must be finite and >= 0");
    if (i > 0 && !(config_.schedule[i].t > config_.schedule[i - 1].t))
      throw std::invalid_argument("FeedbackSwitch: schedule times must be strictly increasing");
  }
  reset();
}

void FeedbackSwitch::reset() {
  active_ = config_.initial;
  next_ = 0;
}

double FeedbackSwitch::feedback(const FeedbackSources& now) const {
  return active_ == SpeedFeedback::Estimator ? now.estimate_speed : now.encoder_speed;
}

FeedbackSwitchResult FeedbackSwitch::request(SpeedFeedback to, const FeedbackSources& now, DriveController& controller) {
  FeedbackSwitchResult r;
  r.answer.value = static_cast<double>(active_);
  if (to == SpeedFeedback::Estimator) {
    if (!now.estimator_present)
      r.answer.reason = "no estimator runs in this deployment";
    else if (!now.have_estimate)
      r.answer.reason = "no estimate received yet";
    else if (now.estimate_age > config_.max_estimate_age)
      r.answer.reason = "the newest estimate is " + std::to_string(now.estimate_age) + " steps old (deadline " +
                        std::to_string(config_.max_estimate_age) + ")";
    else if (!now.estimate_valid)
      r.answer.reason = "the estimate is not valid (estimator not locked)";
    else if (!std::isfinite(now.estimate_speed))
      r.answer.reason = "the estimate is not a finite number";
    if (!r.answer.reason.empty()) {
      r.message = std::string("speed feedback stays on the ") + feedback_name(active_) + ": " + r.answer.reason;
      return r;
    }
  }
  r.answer.accepted = true;
  if (to != active_) {
    const double from_value = feedback(now);
    active_ = to;
    const double to_value = feedback(now);
    controller.transfer_feedback(from_value, to_value);
    r.changed = true;
    r.jump = to_value - from_value;
    char buf[160];
    std::snprintf(buf, sizeof buf, "speed feedback switched %s -> %s (bumpless; the new source reads %+.2f rpm from the old)",
                  feedback_name(to == SpeedFeedback::Estimator ? SpeedFeedback::Encoder : SpeedFeedback::Estimator),
                  feedback_name(to), rad_s_to_rpm(r.jump));
    r.message = buf;
  }
  r.answer.value = static_cast<double>(active_);
  return r;
}

std::optional<FeedbackSwitchResult> FeedbackSwitch::step(double t, const FeedbackSources& now, DriveController& controller) {
  if (next_ >= config_.schedule.size() || t < config_.schedule[next_].t) return std::nullopt;
  const SpeedFeedback to = config_.schedule[next_++].to;
  return request(to, now, controller);
}

}  // namespace drivebench::core
