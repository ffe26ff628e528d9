#pragma once
#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

/// The plant component: runs until the scenario ends; returns a dds::ExitCode.
/// Used by drivebench-plant and by drivebench-composite (several components in one process).
int run_plant(const config::ScenarioConfig& s, const dds::NodeArgs& args);

}  // namespace drivebench::nodes
