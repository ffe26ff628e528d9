// thesis: and telemetry: sections: values reach the config, defaults hold when
// absent, bounds default from criteria:, and bad input names the file and key.
#include <gtest/gtest.h>

#include <filesystem>

#include "scenario_fixture.hpp"

using namespace drivebench;
using cfgtest::ScenarioFiles;

namespace {
class ReproduceSections : public ScenarioFiles {};

void expect_error(const std::string& msg, const std::string& key) {
  EXPECT_NE(msg.find("scenario.yaml: "), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << "no '" << key << "' in: " << msg;
}
}  // namespace

TEST_F(ReproduceSections, TelemetryDefaultsAndValues) {
  const auto d = load("");
  EXPECT_FALSE(d.telemetry.enabled);
  EXPECT_EQ(d.telemetry.rate_hz, 50.0);
  EXPECT_EQ(d.telemetry.sample_hz, 1000.0);
  const auto s = load("telemetry: {enabled: true, rate_hz: 20, sample_hz: 400}\n");
  EXPECT_TRUE(s.telemetry.enabled);
  EXPECT_EQ(s.telemetry.rate_hz, 20.0);
  EXPECT_EQ(s.telemetry.sample_hz, 400.0);
}

TEST_F(ReproduceSections, TelemetryBadValuesNameTheKey) {
  expect_error(error_of("telemetry: {rate_hz: 0}\n"), "telemetry.rate_hz: must be in (0, 1000]");
  expect_error(error_of("telemetry: {rate_hz: 2000}\n"), "telemetry.rate_hz");
  expect_error(error_of("telemetry: {rate_hz: 100, sample_hz: 50}\n"), "telemetry.sample_hz: must be in [rate 100, 20000]");
  expect_error(error_of("telemetry: {enabled: sometimes}\n"), "telemetry.enabled: must be true or false");
  expect_error(error_of("telemetry: {rate: 10}\n"), "telemetry.rate: unknown key");
  EXPECT_EQ(config::check_telemetry({true, 50, 1000}, "a", "b"), "");
  EXPECT_NE(config::check_telemetry({true, 50, 20001}, "a", "--sample-hz").find("--sample-hz: must be in"), std::string::npos);
}

TEST_F(ReproduceSections, ThesisCriteriaBoundsAndDefaults) {
  const auto s = load(R"(criteria: {speed_tracking_percent: 1.5, estimator_error_percent: 2.5, max_current: 4}
thesis:
  figure: Fig 4.14
  title: load steps
  long: true
  criteria:
    max_speed_error_percent: {thesis: "1 %"}
    estimator_error_percent: {}
    peak_current_a: {thesis: "about 5 A"}
    load_step_recovery_s: {thesis: 0.5, max: 0.5, band_percent: 1}
    switching_frequency_hz: {min: 1000}
    torque_ripple_pp_nm: {thesis: "-"}
)");
  ASSERT_TRUE(s.thesis.present);
  EXPECT_EQ(s.thesis.figure, "Fig 4.14");
  EXPECT_EQ(s.thesis.title, "load steps");
  EXPECT_TRUE(s.thesis.long_run);
  ASSERT_EQ(s.thesis.criteria.size(), 6u);
  const auto& c = s.thesis.criteria;
  EXPECT_EQ(c[0].metric, "max_speed_error_percent");  // document order kept
  EXPECT_EQ(c[0].thesis, "1 %");
  EXPECT_DOUBLE_EQ(c[0].limit, 1.5);                   // from criteria.speed_tracking_percent
  EXPECT_DOUBLE_EQ(c[1].limit, 2.5);                   // from criteria.estimator_error_percent
  EXPECT_EQ(c[1].thesis, "-");
  EXPECT_DOUBLE_EQ(c[2].limit, 4.0);                   // from criteria.max_current
  EXPECT_EQ(c[3].thesis, "0.5");
  EXPECT_DOUBLE_EQ(c[3].limit, 0.5);
  EXPECT_TRUE(c[3].at_most);
  EXPECT_DOUBLE_EQ(c[3].band_percent, 1.0);
  EXPECT_LT(c[0].band_percent, 0.0);  // not given: the speed band
  EXPECT_FALSE(c[4].at_most);
  EXPECT_DOUBLE_EQ(c[4].limit, 1000.0);
  EXPECT_TRUE(c[4].judged);
  EXPECT_FALSE(c[5].judged);                           // no bound anywhere: reported only
  EXPECT_FALSE(load("").thesis.present);
}

TEST_F(ReproduceSections, ThesisBadInputNamesTheKey) {
  expect_error(error_of("thesis: {criteria: {windows: {min: 1}}}\n"), "thesis.figure: missing required string");
  expect_error(error_of("thesis: {figure: F}\n"), "thesis.criteria: missing required section");
  expect_error(error_of("thesis: {figure: F, criteria: {}}\n"), "must name at least one metric");
  expect_error(error_of("thesis: {figure: F, criteria: {speed_wobble: {max: 1}}}\n"), "thesis.criteria.speed_wobble: not a metric (known: ");
  expect_error(error_of("thesis: {figure: F, criteria: {windows: {max: 1, min: 0}}}\n"), "thesis.criteria.windows.min: give either max or min");
  expect_error(error_of("thesis: {figure: F, criteria: {windows: {maximum: 1}}}\n"), "thesis.criteria.windows.maximum: unknown key");
  expect_error(error_of("thesis: {figure: F, criteria: {windows: {max: lots}}}\n"), "thesis.criteria.windows.max: must be a number");
  expect_error(error_of("thesis: {figure: F, criteria: {windows: {max: 1, band_percent: 1}}}\n"),
               "thesis.criteria.windows.band_percent: only load_step_recovery_s takes a band");
  expect_error(error_of("thesis: {figure: F, criteria: {load_step_recovery_s: {max: 1, band_percent: 0}}}\n"),
               "thesis.criteria.load_step_recovery_s.band_percent: out of range");
  expect_error(error_of("thesis: {figure: F, long: maybe, criteria: {windows: {max: 1}}}\n"), "thesis.long: must be true or false");
}

// Every scenario of the repository that claims a thesis experiment parses, names a
// figure and has at least one judged criterion (reproduce's exit code depends on them).
TEST_F(ReproduceSections, RepositoryThesisScenariosAreComplete) {
  int experiments = 0, long_runs = 0;
  for (const auto& e : std::filesystem::directory_iterator(cfgtest::source_path("config/scenarios"))) {
    if (e.path().extension() != ".yaml") continue;
    const auto s = config::load_scenario(e.path().string());
    if (!s.thesis.present) continue;
    ++experiments;
    long_runs += s.thesis.long_run;
    EXPECT_FALSE(s.thesis.figure.empty()) << e.path();
    bool judged = false;
    for (const auto& c : s.thesis.criteria) judged = judged || c.judged;
    EXPECT_TRUE(judged) << e.path() << ": no criterion with a bound";
  }
  EXPECT_GE(experiments, 9);
  EXPECT_EQ(long_runs, 2) << "the two NEDC runs are the long ones";
}
