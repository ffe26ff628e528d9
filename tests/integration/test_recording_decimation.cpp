// Per-topic decimation of the recording (issue 7) and what the logger adds at
// close: component configurations and its own cost. Domain 70.
#include <gtest/gtest.h>

#include <filesystem>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

TEST(RecordingDecimation, LoggerAndSimRecordEveryNthStepAndStillJudgeTheRun) {
  const std::string dir = temp_dir("decimation");
  // 2.5 s of the default scenario: the 1200 rpm hold is judged from 1 s on.
  const std::string scenario = scenario_variant(dir, "decimated", {{"duration: 6.0", "duration: 2.5"},
                                                                   {"criteria:", "recording:\n  decimation: {measurements: 10, plant_truth: 4}\n\ncriteria:"}});
  constexpr std::uint64_t kSteps = 25000;
  const std::string run_file = dir + "/run.h5", sim_file = dir + "/sim.h5";
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", run_file, "--domain", "70"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", sim_file});
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  // The run is judged on the decimated tables, and sees all its steps.
  for (const auto* out : {&run.output, &sim.output}) {
    EXPECT_NE(out->find("criteria (speed band"), std::string::npos) << *out;
    EXPECT_NE(out->find("steps 25000"), std::string::npos) << *out;
  }

  for (const auto& file : {run_file, sim_file}) {
    record::H5Reader r(file);
    EXPECT_EQ(r.rows("drive0/measurements"), kSteps / 10) << file;
    EXPECT_EQ(r.rows("drive0/plant_truth"), kSteps / 4) << file;
    EXPECT_EQ(r.rows("drive0/estimate"), kSteps) << file;  // not named: full rate
    EXPECT_EQ(r.table_attributes("drive0/measurements").at("decimation"), "10");
    const auto seq = r.read_u64("drive0/measurements", "seq");
    for (std::size_t i = 0; i < seq.size(); ++i) ASSERT_EQ(seq[i], 10 * i) << file;
  }
  // Same decimated samples in the five-process run and in sim, bit for bit.
  record::H5Reader a(run_file), b(sim_file);
  for (const char* field : {"omega_m", "te", "i_s_alpha", "psi_r_beta"})
    EXPECT_EQ(a.read_f64("drive0/plant_truth", field), b.read_f64("drive0/plant_truth", field)) << field;
  EXPECT_EQ(a.read_f64("drive0/measurements", "i_a"), b.read_f64("drive0/measurements", "i_a"));

  // The logger stored what each component announced, and reported its cost.
  const auto attrs = a.file_attributes();
  for (const char* node : {"plant", "estimator", "controller", "loadgen"})
    EXPECT_NE(attrs.count(std::string("component_config_") + node), 0u) << node;
  EXPECT_NE(attrs.at("component_config_controller").find("controller:"), std::string::npos);
  const std::string logger_log = read_file(dir + "/logger.log");
  EXPECT_NE(logger_log.find("per simulated s"), std::string::npos) << logger_log;
  EXPECT_NE(logger_log.find("recorded"), std::string::npos) << logger_log;
}
