// ScenarioPlayer with a drive-cycle speed reference and a vehicle load, and
// the ScenarioReport accumulator.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "drivebench/core/scenario_player.hpp"

using namespace drivebench::core;

TEST(ScenarioPlayerVehicle, DriveCycleReferenceInMotorRadPerSecond) {
  ScenarioPlayerConfig c;
  c.speed_source = ScenarioPlayerConfig::SpeedSource::DriveCycle;
  c.drive_cycle = std::make_shared<DriveCycle>(DriveCycle::nedc());
  c.drive_cycle_start = 1.0;
  ScenarioPlayer p(c);
  // NEDC t = 13 s is 7.5 km/h -> 2.0833 m/s * 2 / 0.23 = 18.12 rad/s, played at scenario t = 14 s.
  const auto out = p.step({14.0, 0.0}, 1e-4);
  EXPECT_NEAR(out.speed_reference, (7.5 / 3.6) * 2.0 / 0.23, 1e-9);
  EXPECT_NEAR(out.vehicle_speed_reference, 7.5 / 3.6, 1e-12);
  EXPECT_DOUBLE_EQ(out.load_torque, 0.0);  // load still from the (zero) profile
}

TEST(ScenarioPlayerVehicle, DriveCycleReferenceIsRateLimited) {
  ScenarioPlayerConfig c;
  c.speed_source = ScenarioPlayerConfig::SpeedSource::DriveCycle;
  c.drive_cycle = std::make_shared<DriveCycle>(DriveCycle::from_table("step", {{0, 0}, {0.001, 36}, {10, 36}}));
  c.speed_reference.rate_limit = 100.0;  // rad/s^2
  ScenarioPlayer p(c);
  double v = 0.0;
  for (int k = 0; k <= 100; ++k) v = p.step({k * 1e-3, 0.0}, 1e-3).speed_reference;  // 0.1 s
  EXPECT_NEAR(v, 10.0, 1e-9);  // 100 steps of 0.1 rad/s each, well below 10 m/s * 2/0.23 = 87 rad/s
}

TEST(ScenarioPlayerVehicle, VehicleLoadFollowsTheMeasuredSpeed) {
  ScenarioPlayerConfig c;
  c.load_source = ScenarioPlayerConfig::LoadSource::Vehicle;
  ScenarioPlayer p(c);
  const double omega = 1390.0 * 2.0 * 3.14159265358979323846 / 60.0;
  ScenarioOutput out;
  for (int k = 0; k < 10; ++k) out = p.step({k * 1e-4, omega}, 1e-4);
  EXPECT_NEAR(out.load_torque, 3.867, 0.02 * 3.867);  // see VehicleModel.SteadyStateAt1390Rpm...
  EXPECT_NEAR(out.vehicle_speed * 3.6, 60.26, 0.01);
  EXPECT_GT(out.vehicle_distance, 0.0);
  p.reset();
  EXPECT_DOUBLE_EQ(p.step({0.0, omega}, 1e-4).vehicle_distance, 0.0);
}

TEST(ScenarioPlayerVehicle, InertiaFromTheReferenceAcceleration) {
  ScenarioPlayerConfig c;
  c.speed_source = ScenarioPlayerConfig::SpeedSource::DriveCycle;
  c.load_source = ScenarioPlayerConfig::LoadSource::Vehicle;
  c.drive_cycle = std::make_shared<DriveCycle>(DriveCycle::nedc());
  c.vehicle.emulate_inertia = true;
  c.inertia_from_reference = true;
  ScenarioPlayer p(c);
  // At t = 13 s the cycle accelerates at 15/3.6/4 = 1.0417 m/s^2 -> 9.058 rad/s^2 at the motor.
  const auto out = p.step({13.0, 0.0}, 1e-4);
  const double a_m = (15.0 / 3.6 / 4.0) * 2.0 / 0.23;
  EXPECT_NEAR(out.load_torque, (c.vehicle.vehicle.equivalent_inertia() / 0.95 - 0.0023) * a_m, 1e-9);
}

TEST(ScenarioPlayerVehicle, MissingDriveCycleIsRejected) {
  ScenarioPlayerConfig c;
  c.speed_source = ScenarioPlayerConfig::SpeedSource::DriveCycle;
  EXPECT_THROW(ScenarioPlayer{c}, std::invalid_argument);
}

// Synthetic 100 s trace at 100 Hz with known integrals.
TEST(ScenarioReport, SyntheticTraceKnownAnswer) {
  ScenarioReport r({0.23, 2.0, 2.0});
  const double dt = 0.01;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * dt;
    ScenarioSample s;
    s.t = t;
    s.speed = 100.0;                                      // rad/s -> 11.5 m/s
    s.speed_reference = (t >= 30.0 && t < 50.0) ? 105.0 : 100.0;  // 20 s outside the 2 rad/s band
    s.power = t < 60.0 ? 500.0 : -200.0;
    s.torque = k == 1234 ? -4.0 : 3.0;
    r.add(s);
  }
  const auto m = r.summary();
  EXPECT_EQ(m.samples, 10000u);
  EXPECT_NEAR(m.duration, 100.0, 1e-9);
  EXPECT_NEAR(m.distance, 1150.0, 1e-6);               // 11.5 m/s * 100 s
  EXPECT_NEAR(m.energy_drawn_wh, 500.0 * 60.0 / 3600.0, 1e-6);         // 8.333 Wh
  EXPECT_NEAR(m.energy_regenerated_wh, 200.0 * 40.0 / 3600.0, 1e-6);   // 2.222 Wh
  EXPECT_NEAR(m.net_energy_wh, (30000.0 - 8000.0) / 3600.0, 1e-6);
  EXPECT_NEAR(m.drawn_wh_per_km, (30000.0 / 3600.0) / 1.15, 1e-6);    // 7.246 Wh/km
  EXPECT_DOUBLE_EQ(m.peak_torque, 4.0);
  EXPECT_DOUBLE_EQ(m.peak_power_drawn, 500.0);
  EXPECT_DOUBLE_EQ(m.peak_power_regenerated, 200.0);
  EXPECT_NEAR(m.time_outside_band, 20.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.max_speed_error, 5.0);
  EXPECT_NEAR(m.rms_speed_error, std::sqrt(25.0 * 20.0 / 100.0), 1e-9);  // 2.236 rad/s
  r.reset();
  EXPECT_EQ(r.summary().samples, 0u);
  EXPECT_DOUBLE_EQ(r.summary().distance, 0.0);
}

TEST(ScenarioReport, RejectsTimeGoingBackwards) {
  ScenarioReport r;
  r.add({1.0, 0, 0, 0, 0});
  EXPECT_THROW(r.add({0.5, 0, 0, 0, 0}), std::invalid_argument);
}
