#pragma once
// What `drivebench run` reports of a component that died (or failed) during a
// run: its name, how it ended, the last step it reported and what the fault
// reactions did after it, all read from the run's recording (steps, never
// wall-clock time).
#include <cstdint>
#include <string>
#include <vector>

namespace drivebench::cli {

struct ComponentDeath {
  std::string name;   ///< component (process) name: plant, estimator, controller, loadgen, logger, ...
  std::string cause;  ///< "SIGKILL", "exit code 5"
};

/// The plant's own account of the run (its final line), for what the recording
/// cannot tell after the logger's death.
struct PlantAccount {
  bool finished = false;        ///< the plant exited 0
  std::uint64_t periods = 0;    ///< its steps (final line), 0 if unknown
};

/// One line per death, e.g. "estimator died (SIGKILL) at step 1234 (its last
/// recorded estimate); controller fell back to the encoder at step 1435
/// (event 23); the inverter stayed on to step 5999". `run_file` may be partial
/// or unreadable (the logger died, or never started): the lines say so.
std::vector<std::string> describe_deaths(const std::string& run_file, const std::string& drive, const std::vector<ComponentDeath>& deaths,
                                         const PlantAccount& plant);

}  // namespace drivebench::cli
