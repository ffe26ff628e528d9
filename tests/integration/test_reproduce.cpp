// drivebench reproduce on a short DTC experiment (in-process sim, no DDS):
// the table row, the thesis-layout PNG, summary.md/.csv, the exit code of a
// failing criterion and of an unknown experiment; and the waveform-quality
// line (torque ripple, THD, switching frequency) of the run report.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "process.hpp"

using namespace drivebench::testing;

namespace {

/// dtc-load-steps shortened to 2.5 s with one load step at 1.5 s, its thesis:
/// section replaced by `thesis`.
std::string short_dtc(const std::string& dir, const std::string& name, const std::string& thesis) {
  const std::string path = scenario_variant_of("dtc-load-steps.yaml", dir, name,
                                               {{"duration: 12.0", "duration: 2.5"},
                                                {"points: [[0, 0.5], [3, 1.0], [6, 1.5], [9, 2.0]]", "points: [[0, 0.5], [1.5, 1.0]]"},
                                                {"name: dtc-load-steps\n", "name: " + name + "\n"},
                                                // the short run's own criteria: met (the tuned scenario judges the full run)
                                                {"speed_tracking_percent: 2.0", "speed_tracking_percent: 5.0"}});
  std::string text = read_file(path);
  const auto cut = text.find("\nthesis:\n");
  if (cut == std::string::npos) throw std::runtime_error("dtc-load-steps.yaml has no thesis: section");
  const auto qos = text.find("\nqos:", cut);  // appended by scenario_variant_of: keep it
  const std::string tail = qos == std::string::npos ? "" : text.substr(qos);
  write_file(path, text.substr(0, cut) + "\n" + thesis + tail);
  return path;
}

}  // namespace

TEST(Reproduce, ShortExperimentTableFigureSummaryAndExitCodes) {
  const std::string dir = temp_dir("reproduce");
  const std::string scenarios = dir + "/scenarios";
  std::filesystem::create_directories(scenarios);
  short_dtc(scenarios, "dtc-short", R"(thesis:
  figure: Fig 4.14
  title: short load step
  criteria:
    max_speed_error_percent: {thesis: "1 %", max: 50}
    load_step_recovery_s: {thesis: "0.5 s", max: 1.0}
    torque_ripple_pp_nm: {thesis: "-", min: 0.001}
    switching_frequency_hz: {thesis: "-", min: 100}
    current_thd_percent: {thesis: "-"}
)");
  short_dtc(scenarios, "dtc-short-fails", R"(thesis:
  figure: Fig 4.14
  criteria:
    switching_frequency_hz: {thesis: "-", max: 1}
)");

  const std::string report = dir + "/report";
  const auto ok = run_process({bin("drivebench"), "reproduce", "--scenarios", scenarios, "--only", "dtc-short", "--report", report});
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  // One table row per criterion: experiment, figure, criterion, thesis, ours, bound, pass.
  EXPECT_TRUE(std::regex_search(ok.output, std::regex(R"(dtc-short +Fig 4\.14 +max_speed_error_percent +1 % +[0-9.]+ % +<= 50 % +PASS)")))
      << ok.output;
  EXPECT_TRUE(std::regex_search(ok.output, std::regex(R"(dtc-short +Fig 4\.14 +switching_frequency_hz +- +[0-9.]+ Hz +>= 100 Hz +PASS)")))
      << ok.output;
  EXPECT_TRUE(std::regex_search(ok.output, std::regex(R"(current_thd_percent +- +[0-9.]+ % +- +-\n)"))) << "reported, not judged\n" << ok.output;
  EXPECT_EQ(ok.output.find("dtc-short-fails"), std::string::npos) << "--only runs only the named experiment";
  ASSERT_TRUE(std::filesystem::exists(report + "/dtc-short.png")) << ok.output;
  EXPECT_GT(std::filesystem::file_size(report + "/dtc-short.png"), 20000u) << "a six-panel figure";
  EXPECT_TRUE(std::filesystem::exists(report + "/dtc-short/run.h5"));
  const std::string md = read_file(report + "/summary.md");
  EXPECT_NE(md.find("| dtc-short | Fig 4.14 | load_step_recovery_s | 0.5 s |"), std::string::npos) << md;
  EXPECT_NE(md.find("![dtc-short](dtc-short.png)"), std::string::npos) << md;
  const std::string csv = read_file(report + "/summary.csv");
  EXPECT_EQ(csv.rfind("experiment,figure,criterion,thesis,ours,bound,pass\n", 0), 0u) << csv;
  EXPECT_NE(csv.find("dtc-short,Fig 4.14,torque_ripple_pp_nm,-,"), std::string::npos) << csv;

  // The run report's quality line: a DTC leg commutes at most once per 100 us step,
  // so each device switches at most 5 kHz; the hysteresis torque ripple is a fraction of a N m.
  std::smatch q;
  ASSERT_TRUE(std::regex_search(ok.output, q,
                                std::regex(R"(quality: torque ripple ([0-9.]+) N m peak-to-peak, ([0-9.]+) N m rms .*THD ([0-9.]+) %; switching ([0-9]+) Hz)")))
      << ok.output;
  const double pp = std::stod(q[1]), rms = std::stod(q[2]), thd = std::stod(q[3]), fsw = std::stod(q[4]);
  EXPECT_GT(pp, 0.0);
  EXPECT_LT(pp, 5.0);
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, pp);
  EXPECT_GT(thd, 0.0);
  EXPECT_LT(thd, 50.0);
  EXPECT_GT(fsw, 100.0);
  EXPECT_LE(fsw, 5000.0);
  EXPECT_NE(ok.output.find("load steps: recovery into the 5.00 % band, 1.50 s: "), std::string::npos) << ok.output;

  // A failing criterion: exit 6, the row says FAIL.
  const auto bad = run_process({bin("drivebench"), "reproduce", "--scenarios", scenarios, "--only", "dtc-short-fails", "--report", dir + "/r2"});
  EXPECT_EQ(bad.exit_code, 6) << bad.output;
  EXPECT_TRUE(std::regex_search(bad.output, std::regex(R"(dtc-short-fails +Fig 4\.14 +switching_frequency_hz +- +[0-9.]+ Hz +<= 1 Hz +FAIL)")))
      << bad.output;
  EXPECT_NE(bad.output.find("reproduce: 1 criteria failed"), std::string::npos) << bad.output;

  // An unknown experiment: exit 2, named, with the known ones listed.
  const auto unknown = run_process({bin("drivebench"), "reproduce", "--scenarios", scenarios, "--only", "dtc-nope", "--report", dir + "/r3"});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown experiment 'dtc-nope' (experiments in " + scenarios + ": dtc-short-fails, dtc-short)"),
            std::string::npos)
      << unknown.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r3/summary.md"));
}

// --skip-long marks the long experiments skipped without running them (the repository's two
// NEDC scenarios; --only selects them, so nothing else runs).
TEST(Reproduce, SkipLongSkipsTheNedcRuns) {
  const std::string dir = temp_dir("reproduce-long");
  const auto r = run_process({bin("drivebench"), "reproduce", "--only", "vf-vehicle-nedc,dtc-nedc-encoder", "--skip-long", "--report", dir});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reproduce: vf-vehicle-nedc (Fig 3.9 / 3.13): skipped (long run, --skip-long)"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex(R"(dtc-nedc-encoder +Fig 4\.12 +rms_speed_error_percent_rated .* skipped)"))) << r.output;
  EXPECT_NE(r.output.find("(long runs: run without --skip-long)"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/dtc-nedc-encoder/run.h5"));
}
