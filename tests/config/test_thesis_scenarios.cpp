// Every scenario shipped in config/scenarios/ loads (a loop over the
// directory, so a new file is covered without editing this test), plus the
// few facts each thesis experiment depends on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "drivebench/core/types.hpp"
#include "scenario_fixture.hpp"

using namespace drivebench;
using cfgtest::source_path;

namespace {
config::ScenarioConfig scenario(const std::string& name) {
  return config::load_scenario(source_path("config/scenarios/" + name + ".yaml"));
}
double rpm(double rad_s) { return core::rad_s_to_rpm(rad_s); }
}  // namespace

TEST(ThesisScenarios, EveryScenarioFileLoadsAndBuildsItsCoreObjects) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(source_path("config/scenarios")))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 10u);  // vf-speed-steps plus the nine thesis experiments
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    config::ScenarioConfig s;
    ASSERT_NO_THROW(s = config::load_scenario(f.string()));
    EXPECT_EQ(s.name, f.stem().string());
    EXPECT_FALSE(s.description.empty());
    if (!s.pending.empty()) continue;  // e.g. FOC: the controller does not exist yet
    // What `sim` constructs first: the core must accept the loaded configuration.
    EXPECT_NO_THROW(core::Plant plant(s.plant));
    EXPECT_NO_THROW(core::make_speed_estimator(s.estimator, s.controller_motor));
    EXPECT_NO_THROW(core::make_drive_controller(s.controller, s.controller_motor));
    EXPECT_NO_THROW(core::ScenarioPlayer player(s.player));
    if (s.controller.kind == core::ControllerConfig::Kind::Dtc)
      EXPECT_EQ(s.plant.inverter.model, core::InverterConfig::Model::Switching) << "DTC sends switching states";
    if (s.player.load_source == core::ScenarioPlayerConfig::LoadSource::Vehicle &&
        s.plant.load.kind == core::LoadModelConfig::Kind::PowderBrake)
      EXPECT_FALSE(s.player.vehicle.emulate_inertia) << "a brake cannot apply a negative (inertia) load";
  }
}

TEST(ThesisScenarios, ReferencesMatchTheThesisFigures) {
  const auto rev = scenario("vf-reverse");  // Fig 3.7
  core::Profile p(rev.player.speed_reference);
  EXPECT_NEAR(rpm(p.target(2.9)), 1000.0, 1e-9);
  EXPECT_NEAR(rpm(p.target(3.1)), -1000.0, 1e-9);

  const auto steps = scenario("dtc-sensorless-steps");  // Fig 4.13
  EXPECT_EQ(steps.estimator.kind, core::EstimatorConfig::Kind::MesogiFll);
  EXPECT_EQ(steps.feedback, config::Feedback::Estimator);
  std::vector<double> levels;
  for (const auto& [t, v] : steps.player.speed_reference.points) levels.push_back(std::round(rpm(v)));
  EXPECT_EQ(levels, (std::vector<double>{1200, 800, 400, 200, 1200}));

  const auto load = scenario("dtc-load-steps");  // Fig 4.14
  std::vector<double> torques;
  for (const auto& [t, v] : load.player.load_torque.points) torques.push_back(v);
  EXPECT_EQ(torques, (std::vector<double>{0.5, 1.0, 1.5, 2.0}));

  const auto dr = scenario("dtc-reverse");  // Fig 4.15
  core::Profile q(dr.player.speed_reference);
  EXPECT_NEAR(rpm(q.target(21.9)), 1200.0, 1e-9);
  EXPECT_NEAR(rpm(q.target(22.1)), -1200.0, 1e-9);
  EXPECT_NEAR(rpm(q.target(52.1)), 1200.0, 1e-9);

  const auto mm = scenario("dtc-load-steps-irs-mismatch");
  EXPECT_DOUBLE_EQ(mm.controller_motor.Rr, 7.66);  // IRS set for the controller
  EXPECT_DOUBLE_EQ(mm.plant.motor.Rr, 10.64);      // classic set in the plant

  const auto red = scenario("vf-reduced-speed");  // Fig 3.14
  EXPECT_GT(red.criteria.max_current, 0.0);
  EXPECT_NEAR(rpm(red.player.speed_reference.points.back().second), 300.0, 1e-9);

  const auto foc = scenario("foc-speed-steps");  // the reference strategy, no longer pending
  EXPECT_TRUE(foc.pending.empty());
  EXPECT_EQ(foc.controller.kind, core::ControllerConfig::Kind::Foc);
}

TEST(ThesisScenarios, NedcScenariosPlayTheWholeCycleAtRatedScale) {
  for (const char* name : {"vf-vehicle-nedc", "dtc-nedc-encoder"}) {
    SCOPED_TRACE(name);
    const auto s = scenario(name);
    ASSERT_EQ(s.player.speed_source, core::ScenarioPlayerConfig::SpeedSource::DriveCycle);
    EXPECT_NEAR(s.player.drive_cycle->duration(), 1180.0, 1e-9);
    EXPECT_GE(s.duration, s.player.drive_cycle_start + s.player.drive_cycle->duration());
    const double omega_max = core::motor_speed_from_vehicle(s.player.vehicle.vehicle, s.player.drive_cycle->max_speed());
    EXPECT_NEAR(omega_max, s.plant.motor.rated_speed, 1e-9);
    EXPECT_EQ(s.player.load_source, core::ScenarioPlayerConfig::LoadSource::Vehicle);
    EXPECT_EQ(s.feedback, config::Feedback::Encoder);
  }
  EXPECT_EQ(scenario("vf-vehicle-nedc").plant.load.kind, core::LoadModelConfig::Kind::Ideal);
}
