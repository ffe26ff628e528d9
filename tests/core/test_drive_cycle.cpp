#include <gtest/gtest.h>

#include "drivebench/core/csv_table.hpp"
#include "drivebench/core/drive_cycle.hpp"
#include "drivebench/core/vehicle.hpp"

using namespace drivebench::core;

TEST(DriveCycle, NedcTotalsMatchThePublishedCycle) {
  const auto c = DriveCycle::nedc();
  EXPECT_DOUBLE_EQ(c.duration(), 1180.0);
  EXPECT_NEAR(c.distance() / 1000.0, 11.01, 0.02);
  // Mean over the TOTAL time, idling included (the 33.6 km/h usually quoted).
  EXPECT_NEAR(m_s_to_kmh(c.mean_speed()), 33.6, 0.05);
  EXPECT_DOUBLE_EQ(m_s_to_kmh(c.max_speed()), 120.0);
  // Mean while moving is higher (it excludes the standstill periods).
  EXPECT_GT(c.mean_running_speed(), c.mean_speed());
}

TEST(DriveCycle, Ece15AndEudc) {
  const auto e = DriveCycle::ece15();
  EXPECT_DOUBLE_EQ(e.duration(), 195.0);
  EXPECT_NEAR(e.distance() / 1000.0, 1.015, 0.005);
  EXPECT_DOUBLE_EQ(m_s_to_kmh(e.max_speed()), 50.0);
  const auto u = DriveCycle::eudc();
  EXPECT_DOUBLE_EQ(u.duration(), 400.0);
  // NEDC = 4 ECE-15 + EUDC, by distance too.
  EXPECT_NEAR(DriveCycle::nedc().distance(), 4.0 * e.distance() + u.distance(), 1e-6);
}

TEST(DriveCycle, SpeedFollowsTheSegmentList) {
  const auto c = DriveCycle::nedc();
  EXPECT_DOUBLE_EQ(c.speed(5.0), 0.0);                       // idle 0..11 s
  EXPECT_NEAR(m_s_to_kmh(c.speed(13.0)), 7.5, 1e-12);        // ramp 0 -> 15 over 11..15 s
  EXPECT_NEAR(m_s_to_kmh(c.speed(20.0)), 15.0, 1e-12);       // cruise 15..23 s
  EXPECT_NEAR(c.acceleration(13.0), kmh_to_m_s(15.0) / 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.acceleration(20.0), 0.0);
  // Second ECE-15 starts at 195 s and repeats the first.
  EXPECT_NEAR(c.speed(195.0 + 13.0), c.speed(13.0), 1e-12);
  // EUDC (from 780 s): 120 km/h cruise 1116..1126 s.
  EXPECT_NEAR(m_s_to_kmh(c.speed(1120.0)), 120.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.speed(2000.0), 0.0);                    // last value holds
  // distance_at is the integral of speed: check against a midpoint sum at 0.1 s.
  double s = 0.0;
  for (int k = 0; k < 3000; ++k) s += c.speed((k + 0.5) * 0.1) * 0.1;
  EXPECT_NEAR(c.distance_at(300.0), s, 1e-6);
}

TEST(DriveCycle, ScalingToTheMotorRatedSpeed) {
  const VehicleParameters v;  // R 0.23 m, gr 2
  const double rated = 1390.0 * 2.0 * 3.14159265358979323846 / 60.0;
  const auto c = DriveCycle::nedc().scaled_to_motor_speed(v, rated);
  EXPECT_NEAR(motor_speed_from_vehicle(v, c.max_speed()), rated, 1e-9);
  EXPECT_NEAR(m_s_to_kmh(c.max_speed()), 60.27, 0.01);  // 145.56 rad/s * 0.23 / 2 = 16.74 m/s
  const auto h = DriveCycle::nedc().scaled(0.5);
  EXPECT_NEAR(h.distance(), 0.5 * DriveCycle::nedc().distance(), 1e-6);
  EXPECT_THROW(DriveCycle::nedc().scaled(0.0), std::invalid_argument);
}

TEST(DriveCycle, CustomCycles) {
  const auto t = parse_csv_table("time_s,speed_kmh\n0,0\n10,36\n20,36\n", "c.csv");
  const auto c = DriveCycle::from_csv("custom", t);
  EXPECT_NEAR(c.speed(5.0), 5.0, 1e-12);  // 18 km/h
  EXPECT_NEAR(c.distance(), 50.0 + 100.0, 1e-9);
  EXPECT_THROW(DriveCycle::from_table("bad", {{0, 0}, {0, 10}}), std::invalid_argument);
  EXPECT_THROW(DriveCycle::from_table("bad", {{0, 0}, {1, -10}}), std::invalid_argument);
  EXPECT_THROW(DriveCycle::from_table("bad", {{0, 0}}), std::invalid_argument);
  // A segment list with a jump in speed is rejected.
  EXPECT_THROW(DriveCycle::from_segments("bad", {{5, 0, 10}, {5, 20, 20}}), std::invalid_argument);
}

TEST(VehicleSpeed, MotorVehicleConversionRoundTrips) {
  const VehicleParameters v;
  EXPECT_NEAR(vehicle_speed_from_motor(v, 100.0), 11.5, 1e-12);  // 100 * 0.23 / 2
  EXPECT_NEAR(motor_speed_from_vehicle(v, vehicle_speed_from_motor(v, 37.0)), 37.0, 1e-12);
}
