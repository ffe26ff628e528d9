#pragma once
#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

/// The estimator component: runs until the scenario ends; returns a dds::ExitCode.
/// Used by drivebench-estimator and by drivebench-composite (several components in one process).
int run_estimator(const config::ScenarioConfig& s, const dds::NodeArgs& args);

}  // namespace drivebench::nodes
