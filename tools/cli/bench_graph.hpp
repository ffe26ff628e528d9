#pragma once
// The raw Fast DDS graph of the five-process lockstep loop (`bench --only
// graph`): five processes with the loop's topics, types, QoS and lockstep
// order, the same 14 deliveries per step, but no step code, no component
// runtime and no recording. Each node publishes step k of its outputs as soon
// as the inputs step k waits for are at hand, from the Fast DDS callback that
// delivered the last one (as the loop does). It is the reference "over the
// same hops" for part (2): what Fast DDS itself allows for this graph on this
// machine, where the ping-pong measures two hops of it.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "drivebench/config/config.hpp"

namespace drivebench::cli {

/// The roles of the graph, named after the components whose topics they use.
const std::vector<std::string>& graph_roles();

struct GraphSpec {
  config::ScenarioConfig scenario;  ///< domain, drive, QoS (lockstep)
  std::uint64_t steps = 5000;
  /// Starts one node: this binary's `bench --graph-node` arguments; the role,
  /// the steps and the ready file are appended.
  std::vector<std::string> node_argv;
  std::string dir;  ///< the nodes' logs and ready files
  /// As the composed loop: plant, controller, estimator and load generator in
  /// this process (a participant each), the logger apart.
  bool composed = false;
};

struct GraphResult {
  std::uint64_t steps = 0;       ///< measurements the plant node published
  double steps_per_second = 0;   ///< (steps - 1) / (last - first measurement), as part (2)
  /// CPU s of each process from "ready" to the end of its steps (the local
  /// nodes' process first, named "plant" or "plant+controller+...").
  std::vector<std::pair<std::string, double>> cpu_by_process;
  double cpu_seconds() const {
    double s = 0;
    for (const auto& [name, cpu] : cpu_by_process) s += cpu;
    return s;
  }
  std::uint64_t logger_samples = 0;  ///< of the six topics; 6 x steps when nothing was lost
  /// `cpu_s` of CPU time spread over the steps, in us per step.
  double per_step_us(double cpu_s) const { return steps > 0 ? 1e6 * cpu_s / static_cast<double>(steps) : 0.0; }
  double cpu_us_per_step() const { return per_step_us(cpu_seconds()); }
};

/// Runs the plant node (composed: four nodes) in this process and the others as children;
/// throws CommandFailure when a node fails or the graph stalls.
GraphResult lockstep_graph(const GraphSpec& spec);

/// One child node (`bench --graph-node ROLE`): touches `ready_file` once its
/// endpoints matched, runs `steps` steps and prints "graph node ROLE: cpu_s=..
/// samples=..". Exit code 0, or 1 after 10 s without progress.
int graph_node_main(const config::ScenarioConfig& s, const std::string& role, std::uint64_t steps, const std::string& ready_file);

/// CPU time of this process so far, all threads, from /proc/self/task/*/schedstat
/// (the tick-based getrusage under-counts threads that sleep often on this VM).
double process_cpu_seconds();

}  // namespace drivebench::cli
