#pragma once
#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

/// The logger component: records the drive's loop topics and events into
/// `args.out` until the plant finished and every sample arrived; returns a
/// dds::ExitCode (kExitFailure when a lockstep recording is incomplete).
/// Used by drivebench-logger and by drivebench-composite.
int run_logger(const config::ScenarioConfig& s, const dds::NodeArgs& args);

}  // namespace drivebench::nodes
