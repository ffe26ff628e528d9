#pragma once
#include <optional>

#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

/// Command-line overrides of the scenario's `telemetry:` section (absent: the scenario's value).
struct TelemetryOptions {
  std::optional<double> rate_hz;    ///< windows per second of wall time, (0, 1000]
  std::optional<double> sample_hz;  ///< loop samples taken per second of wall time, [rate_hz, 20000]
};

/// The telemetry component: samples the loop topics of the drive with the
/// monitor profile (best effort, keep-last 1: it never slows the loop) and
/// publishes min/max/mean per window on `<drive>/telemetry`. Not a lockstep
/// peer; it ends when the plant has finished (or on SIGINT/SIGTERM).
/// Throws config::ConfigError naming the option (or the scenario key) when a rate is out of range.
int run_telemetry(const config::ScenarioConfig& s, const dds::NodeArgs& args, const TelemetryOptions& o);

}  // namespace drivebench::nodes
