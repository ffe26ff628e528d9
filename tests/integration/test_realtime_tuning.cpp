// Real-time tuning from the scenario: every component applies
// SCHED_FIFO, mlockall and CPU affinity at start of a real-time run, or says
// clearly that the host does not permit it; a CPU that does not exist is a
// configuration error. Domain 72.
#include <gtest/gtest.h>

#include <unistd.h>

#include "process.hpp"

using namespace drivebench::testing;

TEST(RealtimeTuning, ComponentsApplyOrExplainPriorityMemoryLockAndAffinity) {
  const std::string dir = temp_dir("rt-tuning");
  // Plant and controller on different CPUs where there are two: both
  // SCHED_FIFO on CPU 0, a plant that cannot keep up with real time (this
  // VM runs the loop at about a third of it) never sleeps and starves the
  // controller's DDS threads; once discovery failed within 20 s that way.
  const std::string controller_cpu = sysconf(_SC_NPROCESSORS_ONLN) > 1 ? "1" : "0";
  const std::string scenario = scenario_variant(
      dir, "rt", {{"duration: 6.0", "duration: 1.0"},
                  {"max_speed_rpm: 3000}", "max_speed_rpm: 3000, command_timeout_steps: 0}"},  // no trip on a stall
                  {"criteria:", "realtime:\n  priority: 1\n  lock_memory: true\n  cpus: {plant: [0], controller: [" + controller_cpu + "]}\n\ncriteria:"}});
  const auto r = run_process({bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "72",
                              "--report-only"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* node : {"plant", "controller", "estimator"}) {
    const std::string log = read_file(dir + "/" + std::string(node) + ".log");
    const bool fifo = log.find("SCHED_FIFO priority 1") != std::string::npos;
    const bool refused = log.find("realtime.priority 1: SCHED_FIFO not permitted") != std::string::npos;
    EXPECT_TRUE(fifo != refused) << node << ":\n" << log;  // exactly one of the two outcomes is reported
    EXPECT_TRUE(log.find("memory locked") != std::string::npos || log.find("mlockall not permitted") != std::string::npos) << node << ":\n" << log;
    const std::string cpu = std::string(node) == "controller" ? controller_cpu : "0";
    const bool pinned = log.find("pinned to CPU " + cpu) != std::string::npos;
    EXPECT_EQ(pinned, std::string(node) != "estimator") << node << ":\n" << log;  // only the components named in cpus
  }
}

TEST(RealtimeTuning, ACpuThatDoesNotExistIsAConfigurationError) {
  const std::string dir = temp_dir("rt-badcpu");
  const std::string cpu = std::to_string(sysconf(_SC_NPROCESSORS_ONLN) + 3);
  const std::string scenario = scenario_variant(dir, "rt-bad", {{"criteria:", "realtime:\n  cpus: {plant: [" + cpu + "]}\n\ncriteria:"}});
  const auto r = run_process({bin("drivebench-plant"), "--config", scenario, "--mode", "realtime"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("realtime.cpus.plant: CPU " + cpu + " does not exist"), std::string::npos) << r.output;
}
