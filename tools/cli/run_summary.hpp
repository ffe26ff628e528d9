#pragma once
// The numbers of a recorded run, judged against the scenario's criteria.
// Shared by `drivebench run` and `drivebench sim` (same file layout).
#include <string>
#include <vector>

#include "drivebench/config/config.hpp"
#include "drivebench/core/scenario_player.hpp"

namespace drivebench::cli {

struct SegmentResult {
  double t_start = 0.0, t_end = 0.0;  ///< steady-state window, s
  double reference_rpm = 0.0;
  double max_error_percent = 0.0;     ///< max |ref - true speed| / |ref| in the window
  double mean_error_percent = 0.0;
  double estimator_error_percent = -1.0;  ///< mean |est - true| / |ref|; < 0 if no estimate
};

struct RunSummary {
  std::uint64_t steps = 0;
  double simulated_seconds = 0.0;
  double wall_seconds = 0.0;           ///< first to last measurement publication
  double steps_per_second = 0.0;
  double max_current = 0.0;            ///< A peak, plant truth
  std::vector<SegmentResult> segments;
  std::uint64_t late_commands = 0;     ///< real time only
  core::ScenarioSummary report;        ///< distance, energy, peaks (vehicle terms through the scenario's R and gr)
  bool passed = true;
  std::vector<std::string> failures;
};

RunSummary summarize_run(const std::string& h5_path, const config::ScenarioConfig& s);
void print_summary(const RunSummary& r, const config::ScenarioConfig& s, const std::string& title);

}  // namespace drivebench::cli
