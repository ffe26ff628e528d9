// tools/soak.sh judges a soak from `drivebench run`'s verdict on the run
// file, not from a log pattern: a run that trips is "result: FAIL", exit 1;
// a short nominal soak is "result: OK", exit 0. Both at 1 kHz real time for
// two seconds, so a loaded 2-core machine keeps up.
#include <gtest/gtest.h>

#include <filesystem>

#include "process.hpp"

using namespace drivebench::testing;

namespace {

ProcessResult soak(const std::string& dir, const std::string& scenario, const std::string& domain, const std::string& timeout_steps) {
  const std::string build = std::filesystem::path(bin("drivebench")).parent_path().parent_path().string();
  return run_process({source("tools/soak.sh"), "--duration", "2", "--rate-hz", "1000", "--sample", "1", "--domain", domain, "--out", dir,
                      "--scenario", scenario, "--command-timeout-steps", timeout_steps},
                     {"DRIVEBENCH_BUILD_DIR=" + build});
}

}  // namespace

// Both with command_timeout_steps: 0, so that a stall of the loaded machine
// trips neither: the tripping one trips on what it is meant to.

// Domain 152. Over-current limit 0.5 A: far below what the V/f start draws, so
// the plant trips in the first acceleration whatever the machine's load.
TEST(SoakReport, ATrippingRunIsAFailure) {
  const std::string dir = temp_dir("soak-trip");
  const std::string scenario = scenario_variant(dir, "soak-trip", {{"max_current: 12", "max_current: 0.5"}});
  const auto r = soak(dir + "/out", scenario, "152", "0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("  trip: TRIP: plant at step "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  result: FAIL: TRIP: plant at step "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("over-current (fault bits 0x1)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("drivebench run exit code 5"), std::string::npos) << r.output;
}

// Domain 153. The default scenario at a constant 300 rpm: a command held over
// a stall of the loaded machine turns the V/f voltage by a few degrees only
// (at 1200 rpm, 13 late periods at 1 kHz tripped the 12 A limit here).
TEST(SoakReport, ANominalRunPasses) {
  const std::string dir = temp_dir("soak-nominal");
  const std::string scenario = scenario_variant(dir, "soak-nominal", {{"points: [[0, 1200], [2, 1400], [4, 1000]]", "points: [[0, 300]]"}});
  const auto r = soak(dir + "/out", scenario, "153", "0");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("  plant: 2000 of 2000 steps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  trip: none"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  result: OK"), std::string::npos) << r.output;
}
