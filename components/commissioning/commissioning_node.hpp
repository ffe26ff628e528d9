#pragma once
// The commissioning component: drives whatever plant is on the drive's topics
// (emulator or hardware bridge) through an automatic identification run
// (core::CommissioningRun), in place of the controller and the load generator.
#include <string>

#include "drivebench/core/commissioning.hpp"
#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::nodes {

struct CommissioningOutcome {
  int exit_code = dds::kExitOk;      ///< dds::ExitCode
  core::CommissioningStage stage = core::CommissioningStage::DcTest;
  std::string abort_reason;          ///< non-empty when the run aborted (inverter disabled)
  core::CommissioningRecord record;
  std::uint64_t steps = 0;
};

/// Runs the identification sequence `config` against the plant of scenario
/// `s` (its drive, domain, QoS, control period and mode). The plant must run
/// with DRIVEBENCH_PEERS naming "commissioning". After the sequence the
/// inverter stays disabled until the plant finishes its scenario.
CommissioningOutcome run_commissioning(const config::ScenarioConfig& s, const core::CommissioningConfig& config,
                                       const dds::NodeArgs& args);

}  // namespace drivebench::nodes
