// The speed feedback switched at run time through the operator
// parameter path (`drivebench param set controller.feedback encoder|estimator`),
// acknowledged or refused with the reason, bumpless: the run file must show the
// switch events and the true speed held within the scenario's band throughout.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cmath>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

/// vf-speed-steps at a constant 1000 rpm, 1 N m, encoder feedback, with the SOGI-FLL running.
std::string constant_speed(const std::string& dir, const std::string& name, const std::string& duration) {
  return scenario_variant(dir, name,
                          {{"duration: 6.0", "duration: " + duration},
                           {"points: [[0, 1200], [2, 1400], [4, 1000]]", "points: [[0, 1000]]"},
                           // real time: no trip on a stall of the loaded machine (`run` exits 5 on a trip)
                           {"max_speed_rpm: 3000}", "max_speed_rpm: 3000, command_timeout_steps: 0}"}});
}

}  // namespace

// Domain 130: lockstep, encoder -> estimator -> encoder while running.
TEST(FeedbackSwitch, LockstepSwitchesBothWaysAndHoldsTheSpeed) {
  const std::string dir = temp_dir("feedback-switch");
  // 60 s of simulated time is a bound: the test ends the run (plant.end_run)
  // 0.5 s of steps after the switch back.
  const std::string scenario = constant_speed(dir, "switch", "60.0");
  const std::string file = dir + "/run.h5";
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--out", file, "--domain", "130", "--report-only"}, dir + "/bench.log");
  const std::string domain = "130";
  const StepWatch watch(dir, domain);
  // param list answers once the controller runs its loop.
  const auto list = run_process({bin("drivebench"), "param", "list", "controller", "--domain", domain, "--timeout", "60"});
  ASSERT_EQ(list.exit_code, 0) << list.output << read_file(dir + "/bench.log");
  EXPECT_NE(list.output.find("feedback=0"), std::string::npos) << list.output;

  // The motor starts from rest: until the estimator has locked onto the currents the switch
  // is refused with that reason. Ask again until it is accepted (a bounded number of times).
  auto to_est = run_process({bin("drivebench"), "param", "set", "controller.feedback", "estimator", "--domain", domain, "--timeout", "30"});
  for (int attempt = 0; attempt < 60 && to_est.exit_code == 2; ++attempt) {
    EXPECT_NE(to_est.output.find("not locked"), std::string::npos) << to_est.output;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    to_est = run_process({bin("drivebench"), "param", "set", "controller.feedback", "estimator", "--domain", domain, "--timeout", "30"});
  }
  EXPECT_EQ(to_est.exit_code, 0) << to_est.output;
  EXPECT_NE(to_est.output.find("controller.feedback = estimator: accepted"), std::string::npos) << to_est.output;
  ASSERT_TRUE(watch.wait_for_steps(5000)) << "0.5 s on the estimate\n" << read_file(dir + "/bench.log");
  const auto bad = run_process({bin("drivebench"), "param", "set", "controller.feedback", "sensorless", "--domain", domain});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("takes encoder or estimator"), std::string::npos) << bad.output;
  const auto to_enc = run_process({bin("drivebench"), "param", "set", "controller.feedback", "encoder", "--domain", domain, "--timeout", "30"});
  EXPECT_EQ(to_enc.exit_code, 0) << to_enc.output;
  EXPECT_NE(to_enc.output.find("controller.feedback = encoder: accepted"), std::string::npos) << to_enc.output;
  ASSERT_TRUE(watch.wait_for_steps(5000)) << "0.5 s back on the encoder\n" << read_file(dir + "/bench.log");
  const auto end = run_process({bin("drivebench"), "param", "set", "plant.end_run", "1", "--domain", domain, "--timeout", "30"});
  EXPECT_EQ(end.exit_code, 0) << end.output;
  ASSERT_EQ(bench.wait(300), 0) << read_file(dir + "/bench.log");

  record::H5Reader r(file);
  const auto text = r.read_strings("drive0/events", "text");
  const auto code = r.read_u64("drive0/events", "code");
  const auto eseq = r.read_u64("drive0/events", "seq");
  std::vector<std::uint64_t> switches;
  for (std::size_t i = 0; i < text.size(); ++i)
    if (code[i] == 30) switches.push_back(eseq[i]);
  ASSERT_EQ(switches.size(), 2u) << "two switch events";
  for (std::size_t i = 0; i < text.size(); ++i)
    if (code[i] == 30) EXPECT_NE(text[i].find("speed feedback switched"), std::string::npos) << text[i];

  // The controller's recorded feedback follows the switches: the estimate between them.
  const auto cseq = r.read_u64("drive0/inverter_command", "seq");
  const auto fb = r.read_f64("drive0/inverter_command", "speed_feedback");
  const auto menc = r.read_f64("drive0/measurements", "encoder_speed");
  ASSERT_EQ(cseq.size(), menc.size());
  std::size_t differ = 0, between = 0;
  for (std::size_t k = 0; k < cseq.size(); ++k)
    if (cseq[k] > switches[0] && cseq[k] <= switches[1]) {
      ++between;
      differ += fb[k] != menc[k] ? 1 : 0;
    }
  ASSERT_GT(between, 0u);
  EXPECT_GT(differ, between / 2) << "feedback from the estimate between the switches";

  // Bumpless: the true speed never leaves the 2 % band once settled (1 s), switches included.
  const auto tseq = r.read_u64("drive0/plant_truth", "seq");
  const auto w = r.read_f64("drive0/plant_truth", "omega_m");
  double worst = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (tseq[k] >= 10000) worst = std::max(worst, std::abs(w[k] * 60.0 / (2.0 * M_PI) - 1000.0) / 10.0);
  EXPECT_LT(worst, 2.0) << "max speed error " << worst << " % of 1000 rpm; switches at steps " << switches[0] << ", " << switches[1];
}

// Domain 131: real time, no estimator in the deployment: the switch is refused with the reason.
TEST(FeedbackSwitch, RealtimeRefusesTheEstimatorWhenNoneRuns) {
  const std::string dir = temp_dir("feedback-refused");
  // 60 s is a bound: the test ends the run (plant.end_run) once it has the answer.
  const std::string scenario = constant_speed(dir, "refused", "60.0");
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "131",
                    "--components", "plant,controller,loadgen,logger", "--report-only"},
                   dir + "/bench.log");
  const auto r = run_process({bin("drivebench"), "param", "set", "controller.feedback", "estimator", "--domain", "131", "--timeout", "30"});
  EXPECT_EQ(r.exit_code, 2) << r.output << read_file(dir + "/bench.log");
  EXPECT_NE(r.output.find("refused: no estimator runs in this deployment (value in force: encoder)"), std::string::npos) << r.output;
  const auto end = run_process({bin("drivebench"), "param", "set", "plant.end_run", "1", "--domain", "131", "--timeout", "30"});
  EXPECT_EQ(end.exit_code, 0) << end.output;
  EXPECT_EQ(bench.wait(120), 0) << read_file(dir + "/bench.log");
}
