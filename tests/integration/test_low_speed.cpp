// Low-speed sensorless DTC (issue 6) through `drivebench sim`: the shipped
// dtc-low-speed-sweep settings, cut to 800 -> 400 -> 250 rpm at 1.9 N m
// (50 % load) with the realistic sensors, hold every step within the 2 %
// band; the same run with the low-speed measures switched off does not.
#include <gtest/gtest.h>

#include "process.hpp"

using namespace drivebench::testing;

namespace {
const std::pair<std::string, std::string> kShortSweep[] = {
    {"points: [[0, 800], [3, 600], [6, 500], [9, 400], [12, 300], [15, 250], [18, 200], [21, 150]]",
     "points: [[0, 800], [3, 400], [6, 250]]"},
    {"duration: 24.0", "duration: 9.0"},
};
}  // namespace

TEST(LowSpeedSensorless, DtcHolds250RpmAtHalfLoadAndFailsWithoutTheLowSpeedMeasures) {
  const std::string dir = temp_dir("low-speed");
  std::vector<std::pair<std::string, std::string>> edits(std::begin(kShortSweep), std::end(kShortSweep));
  const std::string tuned = scenario_variant_of("dtc-low-speed-sweep.yaml", dir, "low-speed-tuned", edits);
  const auto ok = run_process({bin("drivebench"), "sim", "--scenario", tuned, "--out", dir + "/tuned.h5"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("criteria (speed band 2.00 % after 1.00 s): PASS"), std::string::npos) << ok.output;

  // Flux DC rejection, blend gate, gain schedule and the 20 Hz notch
  // threshold off (the two-stage filter stays): 250 rpm is lost (~20 %).
  edits.push_back({"fast_dc_rejection_hz: 2.0", "fast_dc_rejection_hz: 0"});
  edits.push_back({"speed_blend_gate: 0.005", "speed_blend_gate: 0"});
  edits.push_back({"feedback_notch_min_hz: 20, gain_schedule_rpm: 500", "feedback_notch_min_hz: 5, gain_schedule_rpm: 0"});
  const std::string plain = scenario_variant_of("dtc-low-speed-sweep.yaml", dir, "low-speed-plain", edits);
  const auto bad = run_process({bin("drivebench"), "sim", "--scenario", plain, "--out", dir + "/plain.h5"});
  EXPECT_EQ(bad.exit_code, 6) << bad.output;
  EXPECT_NE(bad.output.find("at 250 rpm"), std::string::npos) << bad.output;
}

TEST(LowSpeedSensorless, DtcHolds150RpmAtHalfLoadAndFailsWithoutTheOffsetVoltageAndCutoffAids) {
  // The whole shipped sweep, 800 -> 150 rpm at 1.9 N m: every hold within 2 %,
  // with the default noise seed and with seed 3 (the worst of the four before:
  // 150 rpm 3.20 %). Without the current-offset calibration, the voltage
  // vector decoding and the scaled ESOGI cut-off, and with the gain floor
  // back at 0.5 (the settings before them), 150 rpm fails (2.7 %).
  const std::string dir = temp_dir("low-speed-150");
  const auto shipped = scenario_variant_of("dtc-low-speed-sweep.yaml", dir, "sweep", {});
  const auto ok = run_process({bin("drivebench"), "sim", "--scenario", shipped, "--out", dir + "/sweep.h5"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("criteria (speed band 2.00 % after 1.00 s): PASS"), std::string::npos) << ok.output;

  const auto seeded = scenario_variant_of("dtc-low-speed-sweep.yaml", dir, "sweep-seed3", {{"  sensors:\n", "  sensors:\n    seed: 3\n"}});
  const auto ok3 = run_process({bin("drivebench"), "sim", "--scenario", seeded, "--out", dir + "/sweep3.h5"});
  EXPECT_EQ(ok3.exit_code, 0) << ok3.output;

  const auto before = scenario_variant_of("dtc-low-speed-sweep.yaml", dir, "sweep-before",
                                          {{"  offset_calibration_time: 0.1\n", "  offset_calibration_time: 0\n"},
                                           {"voltage_vectors: true", "voltage_vectors: false"},
                                           {"dc_cutoff_ratio: 0.3", "dc_cutoff_ratio: 0"},
                                           {"gain_schedule_min_scale: 0.8, offset_calibration_time: 0.1}",
                                            "gain_schedule_min_scale: 0.5, offset_calibration_time: 0}"}});
  const auto bad = run_process({bin("drivebench"), "sim", "--scenario", before, "--out", dir + "/before.h5"});
  EXPECT_EQ(bad.exit_code, 6) << bad.output;
  EXPECT_NE(bad.output.find("at 150 rpm"), std::string::npos) << bad.output;
}
