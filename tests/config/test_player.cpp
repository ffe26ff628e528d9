// reference: and load: sections: drive cycles, CSV tables, the vehicle file.
#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/types.hpp"
#include "scenario_fixture.hpp"

using namespace drivebench;
using cfgtest::ScenarioFiles;
using cfgtest::source_path;

namespace {

class Player : public ScenarioFiles {};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(s, part) EXPECT_TRUE(contains(s, part)) << "'" << (part) << "' not in: " << (s)

const std::string kVehicle = source_path("config/vehicles/thesis-80kg.yaml");

}  // namespace

TEST_F(Player, NedcReferenceLoadsScaledToRatedSpeed) {
  const auto s = load(R"(
reference:
  drive_cycle: {name: nedc, scale_to_rated: true, start: 1.5}
)", false);
  ASSERT_EQ(s.player.speed_source, core::ScenarioPlayerConfig::SpeedSource::DriveCycle);
  ASSERT_TRUE(s.player.drive_cycle);
  EXPECT_NEAR(s.player.drive_cycle->duration(), 1180.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.player.drive_cycle_start, 1.5);
  // Max of the cycle maps to the motor's rated 1390 rpm through the (default thesis) vehicle.
  const double omega_max = core::motor_speed_from_vehicle(s.player.vehicle.vehicle, s.player.drive_cycle->max_speed());
  EXPECT_NEAR(core::rad_s_to_rpm(omega_max), 1390.0, 1e-6);
  // The player plays it: at 1.5 + 11 + 4 s the ECE-15 has reached 15 km/h (scaled by 1390 rpm / 120 km/h).
  core::ScenarioPlayer player(s.player);
  core::ScenarioOutput out;
  for (int k = 0; k <= 165; ++k) out = player.step({0.1 * k, 0.0}, 0.1);
  const double scale = s.player.drive_cycle->max_speed() / core::kmh_to_m_s(120.0);
  EXPECT_NEAR(out.vehicle_speed_reference, scale * core::kmh_to_m_s(15.0), 1e-6);
}

TEST_F(Player, NamedCyclesAndExplicitScale) {
  auto s = load("reference:\n  drive_cycle: {name: ece15, scale: 0.5}\n", false);
  EXPECT_NEAR(s.player.drive_cycle->duration(), 195.0, 1e-9);
  EXPECT_NEAR(s.player.drive_cycle->max_speed(), 0.5 * core::kmh_to_m_s(50.0), 1e-9);
  s = load("reference:\n  drive_cycle: {name: eudc, rate_limit: 600}\n", false);
  EXPECT_NEAR(s.player.drive_cycle->duration(), 400.0, 1e-9);
  EXPECT_NEAR(s.player.speed_reference.rate_limit, core::kTwoPi / 60.0 * 600.0, 1e-12);
}

TEST_F(Player, DriveCycleErrorsNameTheKey) {
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {name: wltp}\n", false), "scenario.yaml: reference.drive_cycle.name");
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {name: nedc, scale: 0.5, scale_to_rated: true}\n", false),
                  "reference.drive_cycle.scale");
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {}\n", false), "reference");
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {name: nedc, scale: -1}\n", false), "reference.drive_cycle.scale");
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {name: nedc, sclae: 1}\n", false), "reference.drive_cycle.sclae");
  // Both a profile and a cycle, or neither.
  EXPECT_CONTAINS(error_of("reference:\n  speed_rpm: {type: constant, value: 1}\n  drive_cycle: {name: nedc}\n", false),
                  "scenario.yaml: reference");
  EXPECT_CONTAINS(error_of("reference: {}\n", false), "scenario.yaml: reference");
}

TEST_F(Player, DriveCycleFromCsv) {
  write("cycle.csv", "# a custom cycle\ntime_s,speed_kmh\n0,0\n10,20\n\n30,20\n40,0\n");
  const auto s = load("reference:\n  drive_cycle: {csv: cycle.csv}\n", false);
  EXPECT_NEAR(s.player.drive_cycle->duration(), 40.0, 1e-12);
  EXPECT_NEAR(s.player.drive_cycle->max_speed(), core::kmh_to_m_s(20.0), 1e-12);
  EXPECT_EQ(s.data_files.size(), 1u);
  EXPECT_CONTAINS(s.data_files.front(), "cycle.csv");
}

TEST_F(Player, CsvErrorsNameScenarioKeyFileAndLine) {
  write("back.csv", "time_s,speed_kmh\n0,0\n10,20\n# comment\n5,20\n");  // line 5 goes back in time
  std::string e = error_of("reference:\n  drive_cycle: {csv: back.csv}\n", false);
  EXPECT_CONTAINS(e, "scenario.yaml: reference.drive_cycle.csv");
  EXPECT_CONTAINS(e, "back.csv:5");
  EXPECT_CONTAINS(e, "monotonic");

  write("nocol.csv", "time_s,velocity\n0,0\n1,1\n");
  e = error_of("reference:\n  drive_cycle: {csv: nocol.csv}\n", false);
  EXPECT_CONTAINS(e, "reference.drive_cycle.csv");
  EXPECT_CONTAINS(e, "nocol.csv:1");
  EXPECT_CONTAINS(e, "speed_kmh");

  write("text.csv", "time_s,torque_Nm\n0,1\n1,one\n");
  e = error_of("load:\n  torque: {type: table, csv: text.csv, value_column: torque_Nm}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.torque.csv");
  EXPECT_CONTAINS(e, "text.csv:3");
  EXPECT_CONTAINS(e, "non-numeric");

  // A time column the core does not recognise by name is still checked, with its line.
  write("custom.csv", "sec,torque_Nm\n0,1\n2,1\n2,3\n");
  e = error_of("load:\n  torque: {type: table, csv: custom.csv, time_column: sec, value_column: torque_Nm}\n");
  EXPECT_CONTAINS(e, "load.torque.csv");
  EXPECT_CONTAINS(e, "custom.csv:4");

  write("neg.csv", "time_s,speed_kmh\n0,0\n1,-5\n");
  e = error_of("reference:\n  drive_cycle: {csv: neg.csv}\n", false);
  EXPECT_CONTAINS(e, "neg.csv:3");

  e = error_of("load:\n  torque: {type: table, csv: missing.csv, value_column: torque_Nm}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.torque.csv");
  EXPECT_CONTAINS(e, "cannot open");
}

TEST_F(Player, TorqueTableProfile) {
  write("load.csv", "time_s,torque_Nm\n0,0.5\n1,1.0\n2,2.0\n");
  auto s = load("load:\n  torque: {type: table, csv: load.csv, value_column: torque_Nm, interpolation: steps, scale: 2}\n");
  ASSERT_EQ(s.player.load_torque.kind, core::ProfileSpec::Kind::Steps);
  ASSERT_EQ(s.player.load_torque.points.size(), 3u);
  EXPECT_DOUBLE_EQ(s.player.load_torque.points[2].second, 4.0);
  core::Profile p(s.player.load_torque);
  EXPECT_DOUBLE_EQ(p.target(1.5), 2.0);
  // Ramps (default) interpolate; a speed table is in rpm.
  write("speed.csv", "time_s,rpm\n0,0\n2,1200\n");
  s = load("reference:\n  speed_rpm: {type: table, csv: speed.csv, value_column: rpm}\n", false);
  EXPECT_NEAR(core::Profile(s.player.speed_reference).target(1.0), core::rpm_to_rad_s(600.0), 1e-9);
  EXPECT_CONTAINS(error_of("load:\n  torque: {type: table, csv: load.csv}\n"), "load.torque.value_column");
  EXPECT_CONTAINS(error_of("load:\n  torque: {type: tabel}\n"), "load.torque.type");
}

TEST_F(Player, ThesisVehicleFileLoads) {
  const auto v = config::load_vehicle(kVehicle);
  const core::VehicleParameters def{};
  EXPECT_EQ(v.vehicle.name, "thesis-80kg");
  EXPECT_DOUBLE_EQ(v.vehicle.mass, 80.0);
  EXPECT_DOUBLE_EQ(v.vehicle.wheel_radius, 0.23);
  EXPECT_DOUBLE_EQ(v.vehicle.gear_ratio, 2.0);
  EXPECT_DOUBLE_EQ(v.vehicle.drivetrain_efficiency, 0.95);
  EXPECT_DOUBLE_EQ(v.vehicle.drag_coefficient, def.drag_coefficient);
  EXPECT_FALSE(v.emulate_inertia);
  EXPECT_DOUBLE_EQ(v.motor_inertia, 0.0023);
  EXPECT_DOUBLE_EQ(v.acceleration_filter_time_constant, 0.1);
  EXPECT_EQ(v.grade.grade_percent.kind, core::ProfileSpec::Kind::Constant);
  EXPECT_DOUBLE_EQ(v.grade.grade_percent.value, 0.0);
}

TEST_F(Player, VehicleLoadWithOverrides) {
  const auto s = load("plant: {load: {model: ideal}}\nload:\n  vehicle: {file: " + kVehicle +
                          ", emulate_inertia: true, motor_inertia_kg_m2: 0.003,"
                          " grade: {axis: time, type: steps, points: [[0, 0], [5, 3]]}}\n");
  EXPECT_EQ(s.player.load_source, core::ScenarioPlayerConfig::LoadSource::Vehicle);
  EXPECT_EQ(s.vehicle_file, kVehicle);
  EXPECT_TRUE(s.player.vehicle.emulate_inertia);
  EXPECT_DOUBLE_EQ(s.player.vehicle.motor_inertia, 0.003);
  EXPECT_EQ(s.player.vehicle.grade.axis, core::RoadGrade::Axis::Time);
  ASSERT_EQ(s.player.vehicle.grade.grade_percent.points.size(), 2u);
  EXPECT_DOUBLE_EQ(s.player.vehicle.grade.grade_percent.points[1].second, 3.0);
  // The road load of the thesis car at 60 km/h is about 3.7 N m at the shaft (section 2.4.8).
  core::VehicleModel m(s.player.vehicle.vehicle);
  EXPECT_NEAR(m.steady_shaft_load(core::kmh_to_m_s(60.0)), 3.7, 0.25);
}

TEST_F(Player, VehicleErrors) {
  // Inertia emulation makes the load negative while braking: a powder brake cannot do that.
  std::string e = error_of("load:\n  vehicle: {file: " + kVehicle + ", emulate_inertia: true}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.vehicle");
  EXPECT_CONTAINS(e, "ideal");
  // Flat road without inertia emulation is fine on the brake (the thesis bench).
  EXPECT_EQ(error_of("load:\n  vehicle: {file: " + kVehicle + "}\n"), "");
  e = error_of("load:\n  vehicle: {file: " + kVehicle + ", inertia_from_reference: true}\nplant: {load: {model: ideal}}\n");
  EXPECT_CONTAINS(e, "load.vehicle.inertia_from_reference");
  e = error_of("load:\n  vehicle: {file: " + kVehicle + "}\n  torque: {type: constant, value: 1}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.vehicle");
  e = error_of("load:\n  vehicle: {file: " + kVehicle + ", grade: {type: constant, value: 150}}\nplant: {load: {model: ideal}}\n");
  EXPECT_CONTAINS(e, "load.vehicle.grade.value");

  const std::string bad = write("bad-vehicle.yaml",
                                "vehicle: {mass_kg: -80, wheel_radius_m: 0.23, rolling_resistance: 0.015, drag_coefficient: 0.2,"
                                " frontal_area_m2: 0.6, gear_ratio: 2, drivetrain_efficiency: 0.95}\n");
  e = error_of("load:\n  vehicle: {file: " + bad + "}\n");
  EXPECT_CONTAINS(e, "bad-vehicle.yaml: vehicle.mass_kg");
  EXPECT_CONTAINS(e, "scenario.yaml: load.vehicle.file");
  write("typo-vehicle.yaml",
        "vehicle: {mass_kg: 80, wheel_radius_m: 0.23, rolling_resistance: 0.015, drag_coefficient: 0.2,"
        " frontal_area_m2: 0.6, gear_ratio: 2, drivetrain_efficiency: 1.5}\n");
  EXPECT_THROW(config::load_vehicle(file("typo-vehicle.yaml")), config::ConfigError);
  try {
    config::load_vehicle(file("typo-vehicle.yaml"));
  } catch (const config::ConfigError& x) {
    EXPECT_CONTAINS(std::string(x.what()), "vehicle.drivetrain_efficiency");
  }
}

TEST_F(Player, VehicleWithDriveCycleAndReferenceInertia) {
  const auto s = load("plant: {load: {model: ideal}}\nreference:\n  drive_cycle: {name: nedc, scale_to_rated: true}\n"
                      "load:\n  vehicle: {file: " + kVehicle + ", emulate_inertia: true, inertia_from_reference: true}\n",
                      false);
  EXPECT_TRUE(s.player.inertia_from_reference);
  EXPECT_EQ(s.player.speed_source, core::ScenarioPlayerConfig::SpeedSource::DriveCycle);
  // Vehicle given twice is refused.
  EXPECT_CONTAINS(error_of("reference:\n  drive_cycle: {name: nedc, vehicle: " + kVehicle + "}\nload:\n  vehicle: {file: " +
                               kVehicle + "}\n", false),
                  "reference.drive_cycle.vehicle");
}

// Dynamometer mode: load.speed_rpm is the shaft speed the load generator
// demands when plant.mechanics.imposed_speed is on; each needs the other.
TEST_F(Player, DynamometerSpeedProfileParsesAndPlays) {
  write("dyno.csv", "time_s,rpm\n0,0\n1,900\n");
  auto s = load("plant:\n  mechanics: {imposed_speed: true}\nload:\n  speed_rpm: {type: ramps, points: [[0, 0], [0.5, 1500]]}\n");
  EXPECT_TRUE(s.plant.mechanics.imposed_speed);
  EXPECT_TRUE(s.player.dynamometer);
  ASSERT_EQ(s.player.load_speed.kind, core::ProfileSpec::Kind::Ramps);
  EXPECT_DOUBLE_EQ(s.player.load_speed.points[1].second, core::rpm_to_rad_s(1500.0));  // rpm in, rad/s inside
  core::ScenarioPlayer player(s.player);
  const auto out = player.step({0.25, 0.0}, 1e-4);
  EXPECT_NEAR(out.load_speed, core::rpm_to_rad_s(750.0), 1e-9);
  EXPECT_EQ(out.load_torque, 0.0);
  // Same profile types as the torque and the reference, tables included.
  s = load("plant:\n  mechanics: {imposed_speed: true}\nload:\n  speed_rpm: {type: table, csv: dyno.csv, value_column: rpm}\n");
  EXPECT_NEAR(core::Profile(s.player.load_speed).target(0.5), core::rpm_to_rad_s(450.0), 1e-9);
  // Without the dynamometer the player demands no speed.
  s = load("load:\n  torque: {type: constant, value: 1.0}\n");
  EXPECT_FALSE(s.player.dynamometer);
  EXPECT_EQ(core::ScenarioPlayer(s.player).step({0.25, 0.0}, 1e-4).load_speed, 0.0);
}

TEST_F(Player, DynamometerErrorsNameTheKey) {
  auto e = error_of("plant:\n  mechanics: {imposed_speed: true}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.speed_rpm: missing");
  EXPECT_CONTAINS(e, "plant.mechanics.imposed_speed");
  e = error_of("plant:\n  mechanics: {imposed_speed: true}\nload:\n  torque: {type: constant, value: 1.0}\n");
  EXPECT_CONTAINS(e, "load.speed_rpm: missing");
  e = error_of("load:\n  speed_rpm: {type: constant, value: 1000}\n");
  EXPECT_CONTAINS(e, "scenario.yaml: load.speed_rpm:");
  EXPECT_CONTAINS(e, "needs plant.mechanics.imposed_speed: true");
  e = error_of("plant:\n  mechanics: {imposed_speed: false}\nload:\n  speed_rpm: {type: constant, value: 1000}\n");
  EXPECT_CONTAINS(e, "needs plant.mechanics.imposed_speed: true");
  e = error_of("plant:\n  mechanics: {imposed_speed: true}\nload:\n  speed_rpm: {type: constant, value: 1000}\n  torque: {type: constant, value: 1.0}\n");
  EXPECT_CONTAINS(e, "load.speed_rpm: give load.speed_rpm (dynamometer) or load.torque, not both");
  EXPECT_CONTAINS(error_of("plant:\n  mechanics: {imposed_speed: true}\nload:\n  speed_rpm: {type: tabel}\n"), "load.speed_rpm.type");
  EXPECT_CONTAINS(error_of("plant:\n  mechanics: {imposed_speed: true}\nload:\n  speed_rpm: {type: constant, value: 3, valeu: 3}\n"), "load.speed_rpm.valeu");
}
