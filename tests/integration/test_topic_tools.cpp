// drivebench topic list/echo/hz/info and ref against a running bench.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <regex>
#include <sstream>
#include <thread>

#include "drivebench/core/types.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "operator_reference.hpp"
#include "process.hpp"

extern char** environ;

using namespace drivebench;
using namespace drivebench::testing;

// A 3 s real-time bench on domain 55; list, hz and echo start with it and
// wait for its samples.
TEST(TopicTools, ListHzAndEchoSeeARunningBench) {
  const std::string dir = temp_dir("topic-tools");
  // No command timeout: each tool's discovery stalls the loop, and `run` exits 5 on a trip.
  const std::string scenario = scenario_variant(dir, "vf-short", {{"duration: 6.0", "duration: 3.0"},
                                                                 {"max_speed_rpm: 3000}", "max_speed_rpm: 3000, command_timeout_steps: 0}"}});
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "55", "--report-only"},
                   dir + "/run.out");
  Background hz({bin("drivebench"), "topic", "hz", "drive0/measurements", "--window", "1", "--domain", "55", "--timeout", "40"}, dir + "/hz.out");
  Background echo({bin("drivebench"), "topic", "echo", "drive0/estimate", "--count", "3", "--field", "omega_m", "--domain", "55", "--timeout", "40"},
                  dir + "/echo.out");
  // Discovery: retry until the plant's writer shows up (the bench may start slowly on a loaded machine).
  std::string listing;
  for (int i = 0; i < 10 && listing.find("drive0/measurements") == std::string::npos; ++i) {
    const auto r = run_process({bin("drivebench"), "topic", "list", "--domain", "55", "--wait", "1.5"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    listing = r.output;
  }
  std::smatch m;
  ASSERT_TRUE(std::regex_search(listing, m, std::regex(R"(drive0/measurements\s+(\S+)\s+(\d+)\s+(\d+)\s+(\S+))"))) << listing;
  EXPECT_EQ(m[1], "drivebench::msg::Measurements") << listing;
  EXPECT_EQ(m[2], "1") << "one writer: the plant\n" << listing;
  EXPECT_GE(std::stoi(m[3]), 3) << "estimator, controller, loadgen, logger (and our monitors) read it\n" << listing;
  EXPECT_NE(listing.find("drive0/status"), std::string::npos) << listing;

  ASSERT_EQ(hz.wait(60), 0) << hz.output();
  const std::string hz_out = hz.output();
  ASSERT_TRUE(std::regex_search(hz_out, m, std::regex(R"(drive0/measurements: rate ([0-9.]+) Hz)"))) << hz_out;
  const double rate = std::stod(m[1]);
  // A wide band (the machine is shared): only that samples flow at roughly the 10 kHz loop rate.
  EXPECT_GT(rate, 1000.0) << hz_out;
  EXPECT_LT(rate, 20000.0) << hz_out;

  ASSERT_EQ(echo.wait(60), 0) << echo.output();
  std::istringstream lines(echo.output());
  int numbers = 0;
  for (std::string l; std::getline(lines, l);) {
    if (l.empty()) continue;
    std::size_t used = 0;
    const double v = std::stod(l, &used);
    EXPECT_EQ(used, l.size()) << "not a number: '" << l << "'";
    EXPECT_TRUE(std::isfinite(v)) << l;
    ++numbers;
  }
  EXPECT_EQ(numbers, 3) << echo.output();
  EXPECT_EQ(bench.wait(120), 0) << bench.output();
}

TEST(TopicTools, UnknownTopicOrFieldIsNamed) {
  auto r = run_process({bin("drivebench"), "topic", "echo", "drive0/torque_demand", "--domain", "56"});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("torque_demand"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "topic", "echo", "drive0/estimate", "--field", "omega_x", "--domain", "56"});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("omega_x"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("omega_m"), std::string::npos) << "lists the real fields: " << r.output;
  r = run_process({bin("drivebench"), "topic", "hz", "nonsense", "--domain", "56"});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("nonsense"), std::string::npos) << r.output;
}

TEST(TopicTools, InfoPrintsTypeAndEveryRecordedField) {
  const auto r = run_process({bin("drivebench"), "topic", "info", "estimate", "--domain", "56", "--wait", "0.2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("drive0/estimate"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("drivebench::msg::Estimate"), std::string::npos) << r.output;
  for (const char* f : {"seq", "sim_time", "omega_m", "psi_s_alpha", "direction", "rejected_samples"})
    EXPECT_TRUE(std::regex_search(r.output, std::regex(std::string(R"(\n\s+)") + f + R"(\s)"))) << f << "\n" << r.output;
}

TEST(TopicTools, EchoWithoutABenchTimesOutNamingTheTopic) {
  const auto r = run_process({bin("drivebench"), "topic", "echo", "drive0/measurements", "--count", "1", "--domain", "57", "--timeout", "1"});
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("drive0/measurements"), std::string::npos) << r.output;
}

// `ref` is a request to the scenario player, answered like `param set`, and
// reaches a lockstep bench as it reaches a real-time one.
TEST(RefTool, LockstepRunTakesTheOperatorReferenceAtAStep) {
  const std::string dir = temp_dir("ref-lockstep");
  // A constant scenario reference; the run is long (a minute of simulated
  // time), so it does not end before the operator speaks: the operator ends it (plant.end_run).
  const std::string scenario =
      scenario_variant(dir, "ref-lockstep", {{"duration: 6.0", "duration: 60.0"},
                                             {"speed_rpm: {type: steps, points: [[0, 1200], [2, 1400], [4, 1000]]}", "speed_rpm: {type: constant, value: 1200}"}});
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "126", "--report-only"}, dir + "/run.out");
  // Once the loop runs (its first measurement is on the bus), so the reference changes mid-run.
  const auto first = run_process({bin("drivebench"), "topic", "echo", "drive0/measurements", "--count", "1", "--domain", "126", "--timeout", "40"});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  // A step (the ramp is the browser test's): the operator may end the run at once, however slowly it ran.
  const auto ref = run_process({bin("drivebench"), "ref", "speed", "900", "--domain", "126", "--timeout", "60"});
  EXPECT_EQ(ref.exit_code, 0) << ref.output;
  EXPECT_NE(ref.output.find("accepted by the scenario player"), std::string::npos) << ref.output;
  // Beyond plant.protection.max_speed_rpm (3000): refused with the reason, nothing changes.
  const auto over = run_process({bin("drivebench"), "ref", "speed", "5000", "--domain", "126", "--timeout", "60"});
  EXPECT_EQ(over.exit_code, 2) << over.output;
  EXPECT_NE(over.output.find("plant.protection.max_speed_rpm"), std::string::npos) << over.output;
  const auto end = run_process({bin("drivebench"), "param", "set", "plant.end_run", "1", "--domain", "126", "--timeout", "60"});
  EXPECT_EQ(end.exit_code, 0) << end.output;
  ASSERT_EQ(bench.wait(120), 0) << read_file(dir + "/run.out");  // the logger found no gap

  record::H5Reader f(dir + "/run.h5");
  const auto k0 = check_operator_takeover(f, core::rpm_to_rad_s(900.0));
  ASSERT_TRUE(k0.has_value());
  EXPECT_GT(*k0, 0u);
  const auto speed = f.read_f64("drive0/reference", "speed");
  EXPECT_NEAR(speed.front(), core::rpm_to_rad_s(1200.0), 1e-9) << "the scenario's reference until the operator's";
}

TEST(RefTool, RealtimeRunTakesTheOperatorReference) {
  const std::string dir = temp_dir("ref-realtime");
  // The loaded 2-core machine runs late: a late command must not trip the plant.
  const std::string scenario = scenario_variant(dir, "ref-realtime", {{"duration: 6.0", "duration: 2.0"},
                                                                      {"protection: {max_current: 12, max_speed_rpm: 3000}",
                                                                       "protection: {max_current: 12, max_speed_rpm: 3000, command_timeout_steps: 20000}"}});
  // Sent as the bench starts: resent until the scenario player answers.
  Background ref({bin("drivebench"), "ref", "speed", "600", "--ramp", "6000", "--domain", "127", "--timeout", "60"}, dir + "/ref.out");
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "127",
                                "--report-only"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(ref.wait(60), 0) << ref.output();
  EXPECT_NE(ref.output().find("accepted by the scenario player"), std::string::npos) << ref.output();

  const double want = core::rpm_to_rad_s(600.0);
  record::H5Reader f(dir + "/run.h5");
  const auto speed = f.read_f64("drive0/reference", "speed");
  ASSERT_GT(speed.size(), 10u);
  EXPECT_EQ(speed.back(), want) << "the player's last reference is the operator's";
  const auto used = f.read_f64("drive0/inverter_command", "speed_reference");
  ASSERT_FALSE(used.empty());
  EXPECT_EQ(used.back(), want) << "the controller's last step used the operator's reference";
}

TEST(RefTool, WithoutAScenarioPlayerNoAnswerIsAnError) {
  const auto r = run_process({bin("drivebench"), "ref", "speed", "600", "--domain", "128", "--timeout", "1"});
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("no answer from the scenario player"), std::string::npos) << r.output;
}
