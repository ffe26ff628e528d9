#include "drivebench/core/load_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "drivebench/core/csv_table.hpp"
#include "drivebench/core/types.hpp"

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
      return spec_.offset + spec_.amplitude * std::sin(kTwoPi * spec_.frequency * t + spec_.phase);
    case ProfileSpec::Kind::Steps: {
      // Before the first point the first value holds; binary search keeps long tables cheap.
      const auto& p = spec_.points;
      const auto it = std::upper_bound(p.begin(), p.end(), t, [](double x, const auto& pt) { return x < pt.first; });
      return it == p.begin() ? p.front().second : (it - 1)->second;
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

ProfileSpec profile_from_table(const CsvTable& table, std::string_view time_column, std::string_view value_column,
                               ProfileSpec::Kind kind, double scale, double rate_limit) {
  if (kind != ProfileSpec::Kind::Steps && kind != ProfileSpec::Kind::Ramps)
    throw std::invalid_argument("a table profile must be Steps or Ramps");
  std::size_t it = 0, iv = 0;
  try {
    it = table.column_index(time_column);
  } catch (const std::out_of_range&) {
    throw std::invalid_argument("profile table has no time column '" + std::string(time_column) + "'");
  }
  try {
    iv = table.column_index(value_column);
  } catch (const std::out_of_range&) {
    throw std::invalid_argument("profile table has no value column '" + std::string(value_column) + "'");
  }
  ProfileSpec s;
  s.kind = kind;
  s.rate_limit = rate_limit;
  s.points.reserve(table.rows.size());
  for (const auto& r : table.rows) s.points.emplace_back(r[it], r[iv] * scale);
  Profile check(s);  // validates monotonic times and the rate limit now, not at first use
  return s;
}

}  // namespace drivebench::core
