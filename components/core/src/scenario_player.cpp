#include "drivebench/core/scenario_player.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drivebench::core {

Profile::Profile(ProfileSpec spec) : spec_(std::move(spec)) {
  const bool tabular = spec_.kind == ProfileSpec::Kind::Steps || spec_.kind == ProfileSpec::Kind::Ramps;
  if (tabular && spec_.points.empty()) throw std::invalid_argument("profile needs at least one point");
  for (std::size_t i = 1; i < spec_.points.size(); ++i) {
    if (!(spec_.points[i].first > spec_.points[i - 1].first))
      throw std::invalid_argument("profile times must be strictly increasing (point " + std::to_string(i) + ")");
  }
  if (!(spec_.rate_limit > 0.0)) throw std::invalid_argument("profile rate_limit must be > 0");
}

void Profile::reset() {
  last_ = 0.0;
  started_ = false;
}

double Profile::target(double t) const {
  switch (spec_.kind) {
    case ProfileSpec::Kind::Constant:
      return spec_.value;
    case ProfileSpec::Kind::Sine:
      return spec_.offset + spec_.amplitude * std::sin(2.0 * 3.14159265358979323846 * spec_.frequency * t + spec_.phase);
    case ProfileSpec::Kind::Steps: {
      // Before the first point the first value holds.
      double v = spec_.points.front().second;
      for (const auto& [ti, vi] : spec_.points) {
        if (t >= ti) v = vi; else break;
      }
      return v;
    }
    case ProfileSpec::Kind::Ramps: {
      const auto& p = spec_.points;
      if (t <= p.front().first) return p.front().second;
      if (t >= p.back().first) return p.back().second;
      const auto it = std::upper_bound(p.begin(), p.end(), t, [](double x, const auto& pt) { return x < pt.first; });
      const auto& b = *it;
      const auto& a = *(it - 1);
      return a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first);
    }
  }
  return 0.0;
}

double Profile::step(double t, double dt) {
  const double goal = target(t);
  if (!started_ || !std::isfinite(spec_.rate_limit)) {
    // The first sample starts at the profile's value: a rate limit shapes changes, not the initial condition.
    started_ = true;
    last_ = goal;
    return last_;
  }
  const double max_change = spec_.rate_limit * dt;
  last_ += std::clamp(goal - last_, -max_change, max_change);
  return last_;
}

ScenarioPlayer::ScenarioPlayer(const ScenarioPlayerConfig& config)
    : speed_(config.speed_reference), load_(config.load_torque) {}

void ScenarioPlayer::reset() {
  speed_.reset();
  load_.reset();
}

ScenarioOutput ScenarioPlayer::step(const ScenarioInput& in, double dt) {
  return {speed_.step(in.t, dt), load_.step(in.t, dt)};
}

}  // namespace drivebench::core
