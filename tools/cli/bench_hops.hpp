#pragma once
// Per-hop latencies of a lockstep run, from the seq and publish stamps the
// logger recorded (every loop sample carries both; one host, CLOCK_MONOTONIC).
// A hop is "publish time of the sample a component wrote minus publish time of
// the sample it waited for": transport + wake-up + the component's own step.
#include <cstddef>
#include <string>
#include <vector>

namespace drivebench::cli {

struct HopStats {
  std::string name;        ///< JSON key, e.g. "measurement_to_command"
  std::string path;        ///< what it spans, e.g. "plant -> controller (+ controller step)"
  std::size_t samples = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

/// The hops of a lockstep run file; a topic that was not recorded (or
/// decimated so no pair lines up) gives a hop with 0 samples.
std::vector<HopStats> lockstep_hops(const std::string& run_file);

}  // namespace drivebench::cli
