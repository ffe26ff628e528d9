// Per-topic decimation of the recording and what the logger adds at
// close: component configurations and its own cost. Domain 70.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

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

  // The logger's readers are filtered to every Nth step, and in lockstep the
  // plant's writers did the filtering: they sent the logger 2 500 of 25 000
  // measurements and 6 250 of 25 000 truths, so the logger filtered nothing.
  const std::string logger_report = read_file(dir + "/logger.log");
  EXPECT_TRUE(std::regex_search(logger_report, std::regex(R"(measurements\s+2500\s+2500\s+0\s+2500\s+10\s+0)"))) << logger_report;
  EXPECT_TRUE(std::regex_search(logger_report, std::regex(R"(plant_truth\s+6250\s+6250\s+0\s+6250\s+4\s+0)"))) << logger_report;
  EXPECT_TRUE(std::regex_search(logger_report, std::regex(R"(estimate\s+25000\s+25000\s+0\s+25000\s+1\s+0)"))) << logger_report;
  EXPECT_EQ(logger_report.find("every-Nth-step filters"), std::string::npos) << logger_report;
  const std::string plant_log = read_file(dir + "/plant.log");
  EXPECT_NE(plant_log.find("every-Nth-step filters let 8750 of 50000 samples through"), std::string::npos) << plant_log;

  // The logger stored each component's scenario digest beside the one text, and reported its cost.
  const auto attrs = a.file_attributes();
  for (const char* node : {"plant", "estimator", "controller", "loadgen"})
    EXPECT_EQ(attrs.at(std::string("component_config_digest_") + node), attrs.at("config_digest")) << node;
  EXPECT_EQ(attrs.count("component_config_differs"), 0u);
  EXPECT_NE(logger_report.find("per simulated s"), std::string::npos) << logger_report;
  EXPECT_NE(logger_report.find("recorded"), std::string::npos) << logger_report;
}
