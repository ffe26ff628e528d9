#include <CLI/CLI.hpp>

#include "telemetry_node.hpp"

int main(int argc, char** argv) {
  drivebench::nodes::TelemetryOptions o;
  return drivebench::dds::run_node(
      "telemetry", "drivebench-telemetry: decimated min/max/mean telemetry of a drive for monitors (<drive>/telemetry)", argc, argv,
      [&o](const drivebench::config::ScenarioConfig& s, const drivebench::dds::NodeArgs& a) { return drivebench::nodes::run_telemetry(s, a, o); },
      [&o](CLI::App& app, drivebench::dds::NodeArgs&) {
        app.add_option("--rate-hz", o.rate_hz, "telemetry windows per second, (0, 1000] (default: scenario telemetry.rate_hz, 50)");
        app.add_option("--sample-hz", o.sample_hz, "loop samples taken per second, [rate-hz, 20000] (default: scenario telemetry.sample_hz, 1000)");
      });
}
