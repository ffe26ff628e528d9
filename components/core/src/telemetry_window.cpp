#include "drivebench/core/telemetry_window.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drivebench::core {

void TelemetryWindow::reset() {
  samples_ = 0;
  first_ = last_ = TelemetrySample{};
  min_.fill(std::numeric_limits<double>::infinity());
  max_.fill(-std::numeric_limits<double>::infinity());
  sum_.fill(0.0);
  count_.fill(0);
}

void TelemetryWindow::step(const TelemetrySample& s) {
  if (samples_ == 0) first_ = s;
  last_ = s;
  ++samples_;
  for (std::size_t i = 0; i < s.value.size(); ++i) {
    const double v = s.value[i];
    if (std::isnan(v)) continue;
    min_[i] = std::min(min_[i], v);
    max_[i] = std::max(max_[i], v);
    sum_[i] += v;
    ++count_[i];
  }
}

TelemetryFrame TelemetryWindow::frame() const {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  TelemetryFrame f;
  f.first_seq = first_.seq;
  f.last_seq = last_.seq;
  f.sim_time = last_.sim_time;
  f.samples = samples_;
  f.psi_s = last_.psi_s;
  f.inverter_enabled = last_.inverter_enabled;
  f.faults = last_.faults;
  for (std::size_t i = 0; i < f.stats.size(); ++i) {
    auto& st = f.stats[i];
    st.count = count_[i];
    if (count_[i] == 0) {
      st.min = st.max = st.mean = nan;
    } else {
      st.min = min_[i];
      st.max = max_[i];
      st.mean = sum_[i] / static_cast<double>(count_[i]);
    }
  }
  return f;
}

}  // namespace drivebench::core
