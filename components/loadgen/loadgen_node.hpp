#pragma once
#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

/// The loadgen component: runs until the scenario ends; returns a dds::ExitCode.
/// Used by drivebench-loadgen and by drivebench-composite (several components in one process).
int run_loadgen(const config::ScenarioConfig& s, const dds::NodeArgs& args);

}  // namespace drivebench::nodes
