// `telemetry:` section: rate and sampling of drivebench-telemetry, and whether
// `drivebench run` starts it with the default components.
#include <cstdio>

#include "drivebench/config/config.hpp"

namespace drivebench::config {

namespace {
std::string text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

std::string check_telemetry(const TelemetryConfig& t, const std::string& what_rate, const std::string& what_sample) {
  // sample_hz >= rate_hz: a window must hold at least one sample.
  if (!(t.rate_hz > 0.0 && t.rate_hz <= 1000.0)) return what_rate + ": must be in (0, 1000] Hz (got " + text(t.rate_hz) + ")";
  if (!(t.sample_hz >= t.rate_hz && t.sample_hz <= 20000.0))
    return what_sample + ": must be in [rate " + text(t.rate_hz) + ", 20000] Hz (got " + text(t.sample_hz) + ")";
  return "";
}

TelemetryConfig parse_telemetry(const Node& n) {
  TelemetryConfig t;
  t.enabled = n.boolean("enabled", t.enabled);
  t.rate_hz = n.number("rate_hz", t.rate_hz);
  t.sample_hz = n.number("sample_hz", t.sample_hz);
  n.finish();
  // One rule for the YAML keys and the command-line options (drivebench-telemetry).
  const std::string why = check_telemetry(t, "rate_hz", "sample_hz");
  if (!why.empty()) {
    const auto colon = why.find(':');
    n.fail(why.substr(0, colon), why.substr(colon + 2));
  }
  return t;
}

}  // namespace drivebench::config
