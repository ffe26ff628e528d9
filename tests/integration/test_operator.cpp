// Operator commands against a running bench: runtime parameters through the
// parameter topic, acknowledged or refused with the reason, and fault reset.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "process.hpp"

using namespace drivebench::testing;

TEST(Operator, ParametersAreAcknowledgedOrRefusedWithTheReason) {
  const std::string dir = temp_dir("operator");
  std::string text = read_file(source("config/scenarios/vf-speed-steps.yaml"));
  auto replace = [&](const std::string& from, const std::string& to) { text.replace(text.find(from), from.size(), to); };
  // Outlives every command below however slowly a loaded machine runs it; the
  // test ends the run with plant.end_run once they are done.
  replace("duration: 6.0", "duration: 120.0");
  // No command timeout: a stall of the loaded machine must not trip the plant (`run` exits 5 on a trip).
  replace("max_speed_rpm: 3000}", "max_speed_rpm: 3000, command_timeout_steps: 0}");
  replace("motor: ../motors/thesis-classic.yaml", "motor: " + source("config/motors/thesis-classic.yaml"));
  replace("file: ../qos/drivebench.xml", "file: " + source("config/qos/drivebench.xml"));
  write_file(dir + "/rt.yaml", text);
  Background bench({bin("drivebench"), "run", "--scenario", dir + "/rt.yaml", "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "47",
                    "--report-only"},
                   dir + "/bench.log");
  const std::string domain = "47";
  const auto list = run_process({bin("drivebench"), "param", "list", "controller", "--domain", domain, "--timeout", "30"});
  ASSERT_EQ(list.exit_code, 0) << list.output << read_file(dir + "/bench.log");
  EXPECT_NE(list.output.find("kp="), std::string::npos) << list.output;

  const auto reset = run_process({bin("drivebench"), "fault", "reset", "--domain", domain});
  EXPECT_EQ(reset.exit_code, 0) << reset.output;
  EXPECT_NE(reset.output.find("plant.fault_reset = 1: accepted"), std::string::npos) << reset.output;

  const auto ok = run_process({bin("drivebench"), "param", "set", "controller.kp", "2", "--domain", domain});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("controller.kp = 2: accepted"), std::string::npos) << ok.output;

  const auto neg = run_process({bin("drivebench"), "param", "set", "controller.kp", "-1", "--domain", domain});
  EXPECT_EQ(neg.exit_code, 2) << neg.output;
  EXPECT_NE(neg.output.find("refused: kp must be >= 0"), std::string::npos) << neg.output;
  EXPECT_NE(neg.output.find("value in force: 2"), std::string::npos) << "the accepted change stays: " << neg.output;

  const auto unknown = run_process({bin("drivebench"), "param", "set", "controller.bogus", "1", "--domain", domain});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown parameter 'bogus'"), std::string::npos) << unknown.output;

  const auto bad = run_process({bin("drivebench"), "param", "set", "controllerkp", "1", "--domain", domain});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;

  const auto end = run_process({bin("drivebench"), "param", "set", "plant.end_run", "1", "--domain", domain});
  EXPECT_EQ(end.exit_code, 0) << end.output;
  EXPECT_EQ(bench.wait(180), 0) << read_file(dir + "/bench.log");
}

TEST(Operator, NoAnswerIsReported) {
  const auto r = run_process({bin("drivebench"), "param", "set", "controller.kp", "1", "--domain", "48", "--timeout", "1"});
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("no answer from 'controller'"), std::string::npos) << r.output;
  // How far discovery got: nothing runs on domain 48.
  EXPECT_NE(r.output.find("0 participants discovered (0 still there), requests matched 0 readers"), std::string::npos) << r.output;
}
