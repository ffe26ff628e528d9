#pragma once
// The in-process simulation of a scenario (no DDS): the step order and the
// samples each algorithm sees are exactly those of the lockstep processes, so
// the recorded values are identical. Used by `drivebench sim` and `drivebench reproduce`.
#include <cstdint>
#include <string>

#include "drivebench/config/config.hpp"

namespace drivebench::cli {

struct SimulationResult {
  std::uint64_t steps = 0;
  double wall_seconds = 0.0;
};

/// Runs `s` (loaded, not pending; forced to lockstep) and records every loop topic into `out`
/// (the run file layout of the logger) unless `out` is empty. Throws record::RecordError when
/// the file cannot be written, std::invalid_argument from the core on bad parameters.
SimulationResult simulate(const config::ScenarioConfig& s, const std::string& out);

}  // namespace drivebench::cli
