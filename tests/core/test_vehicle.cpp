#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/vehicle.hpp"

using namespace drivebench::core;

TEST(VehicleParameters, DefaultsAreTableA2AndValid) {
  const VehicleParameters p;
  EXPECT_TRUE(validate(p).empty());
  EXPECT_DOUBLE_EQ(p.mass, 80.0);
  EXPECT_DOUBLE_EQ(p.rotating_mass_factor(), 1.05);  // 1.04 + 0.0025 * 2^2
  // delta m R^2 / gr^2 = 1.05 * 80 * 0.0529 / 4 = 1.1109 kg m^2
  EXPECT_NEAR(p.equivalent_inertia(), 1.1109, 1e-4);
  VehicleParameters bad;
  bad.mass = -1.0;
  bad.drivetrain_efficiency = 1.2;
  const auto e = validate(bad);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NE(e[0].find("mass"), std::string::npos);
  EXPECT_NE(e[1].find("drivetrain_efficiency"), std::string::npos);
  EXPECT_THROW(VehicleModel{bad}, std::invalid_argument);
}

// Thesis section 2.4.8: at 1390 rpm the EV runs at about 60 km/h.
// Hand calculation with Table A.2:
//   Omega = 1390 * 2 pi / 60 = 145.56 rad/s, V = Omega R / gr = 145.56 * 0.23 / 2 = 16.74 m/s = 60.26 km/h
//   F_rr = 0.015 * 80 * 9.81 = 11.77 N
//   F_ad = 0.5 * 1.2 * 0.2 * 0.6 * 16.74^2 = 0.072 * 280.2 = 20.18 N
//   road torque at the shaft (eq. 2.39) = 31.95 * 0.23 / 2 = 3.674 N m   (THESIS-NOTES' "about 3.7 N m")
//   divided by eta = 0.95 while motoring: 3.867 N m
TEST(VehicleModel, SteadyStateAt1390RpmMatchesTheHandCalculation) {
  const VehicleModel car{VehicleParameters{}};
  const double omega = 1390.0 * 2.0 * 3.14159265358979323846 / 60.0;
  const double v = vehicle_speed_from_motor(car.parameters(), omega);
  EXPECT_NEAR(m_s_to_kmh(v), 60.0, 0.5);
  const auto f = car.road_forces(v, 0.0);
  EXPECT_NEAR(f.rolling, 11.77, 0.01);
  EXPECT_NEAR(f.aerodynamic, 20.18, 0.01);
  EXPECT_DOUBLE_EQ(f.climbing, 0.0);
  const double road_torque_ideal = f.total() * 0.23 / 2.0;
  EXPECT_NEAR(road_torque_ideal, 3.7, 0.02 * 3.7);
  EXPECT_NEAR(car.steady_shaft_load(v), 3.867, 0.02 * 3.867);
  EXPECT_NEAR(car.steady_shaft_load(v), road_torque_ideal / 0.95, 1e-12);
  // Road power 3.674 N m * 145.56 rad/s = 535 W is within the motor's 0.55 kW; with the
  // drivetrain loss the motor delivers 563 W, 2.3 % over its rating (steady 60 km/h is the limit).
  EXPECT_LT(road_torque_ideal * omega, 550.0);
  EXPECT_NEAR(car.steady_shaft_load(v) * omega, 563.0, 1.0);
}

TEST(VehicleModel, ForcesHaveTheRightSigns) {
  VehicleParameters p;
  p.headwind = 5.0;
  const VehicleModel car{p};
  // Headwind: air speed 10 + 5 m/s.
  EXPECT_NEAR(car.road_forces(10.0, 0.0).aerodynamic, 0.072 * 225.0, 1e-9);
  // Reversing into no wind: drag and rolling push forward (oppose the motion).
  const VehicleModel still{VehicleParameters{}};
  EXPECT_LT(still.road_forces(-10.0, 0.0).aerodynamic, 0.0);
  EXPECT_LT(still.road_forces(-10.0, 0.0).rolling, 0.0);
  // At rest: no rolling force, but a hill still pulls.
  const double alpha = std::atan(0.1);
  EXPECT_DOUBLE_EQ(still.road_forces(0.0, alpha).rolling, 0.0);
  EXPECT_NEAR(still.road_forces(0.0, alpha).climbing, 80.0 * 9.81 * std::sin(alpha), 1e-9);  // 78.1 N
  EXPECT_LT(still.road_forces(5.0, -alpha).climbing, 0.0);
}

TEST(VehicleModel, EfficiencyDividesWhenMotoringAndMultipliesWhenBraking) {
  const VehicleModel car{VehicleParameters{}};
  const double ideal = 100.0 * 0.23 / 2.0;
  EXPECT_NEAR(car.shaft_torque_from_wheel_force(100.0, 10.0), ideal / 0.95, 1e-12);
  EXPECT_NEAR(car.shaft_torque_from_wheel_force(-100.0, 10.0), -ideal * 0.95, 1e-12);  // regeneration
  for (double f : {-50.0, 30.0})
    EXPECT_NEAR(car.wheel_force_from_shaft_torque(car.shaft_torque_from_wheel_force(f, 10.0), 10.0), f, 1e-12);
}

TEST(VehicleModel, GradeFromDistanceTable) {
  RoadGrade g;
  g.axis = RoadGrade::Axis::Distance;
  g.grade_percent.kind = ProfileSpec::Kind::Ramps;
  g.grade_percent.points = {{0.0, 0.0}, {100.0, 10.0}};
  const VehicleModel car{VehicleParameters{}, g};
  EXPECT_NEAR(car.grade_angle(50.0, 999.0), std::atan(0.05), 1e-12);
  EXPECT_NEAR(car.grade_angle(500.0, 0.0), std::atan(0.10), 1e-12);
  RoadGrade gt;
  gt.axis = RoadGrade::Axis::Time;
  gt.grade_percent.kind = ProfileSpec::Kind::Steps;
  gt.grade_percent.points = {{0.0, 0.0}, {10.0, -4.0}};
  const VehicleModel car2{VehicleParameters{}, gt};
  EXPECT_NEAR(car2.grade_angle(0.0, 11.0), std::atan(-0.04), 1e-12);
}

TEST(VehicleModel, CoastDownDeceleratesByTheRoadForceOverDeltaM) {
  VehicleModel car{VehicleParameters{}};
  car.reset(20.0);
  const auto out = car.step({0.0, 0.0}, 1e-3);
  // (0.072 * 400 + 11.772) / (1.05 * 80) = 40.57 / 84 = 0.4830 m/s^2
  EXPECT_NEAR(out.acceleration, -(0.072 * 400.0 + 11.772) / 84.0, 1e-9);
  EXPECT_LT(out.speed, 20.0);
}

TEST(VehicleModel, ConstantTorqueReachesTheSpeedWhereLoadEqualsTorque) {
  VehicleModel car{VehicleParameters{}};
  const double v_target = 10.0;
  const double torque = car.steady_shaft_load(v_target);
  car.reset(0.0);
  VehicleModel::Output out;
  // Time constant delta m / (dF_ad/dV) = 84 / (0.144 * 10) = 58 s: 600 s is > 10 of them.
  for (int k = 0; k < 60000; ++k) out = car.step({k * 0.01, torque}, 0.01);
  EXPECT_NEAR(out.speed, v_target, 1e-3);
  EXPECT_NEAR(out.motor_speed, motor_speed_from_vehicle(car.parameters(), out.speed), 1e-12);
  EXPECT_GT(out.distance, 0.0);
}

TEST(VehicleLoad, SteadySpeedGivesTheRoadLoad) {
  VehicleLoad load{VehicleLoadConfig{}};
  const double omega = 145.56;
  VehicleLoad::Output out;
  for (int k = 0; k < 100; ++k) out = load.step({k * 1e-3, omega}, 1e-3);
  EXPECT_NEAR(out.load_torque, load.model().steady_shaft_load(out.vehicle_speed), 1e-12);
  EXPECT_DOUBLE_EQ(out.inertia_torque, 0.0);
  EXPECT_NEAR(out.distance, vehicle_speed_from_motor(VehicleParameters{}, omega) * 99e-3, 1e-9);
}

// Inertia emulation, closed loop: a bench motor of J = 0.0023 kg m^2 driven by a
// constant torque against the emulated vehicle must accelerate like the car
// itself (VehicleModel driven by the same torque), although the real inertia
// is 480 times smaller. The derivative of the measured speed is filtered with
// tau = 0.1 s; 10 kHz as on the bench.
TEST(VehicleLoad, InertiaEmulationMakesTheBenchAccelerateLikeTheCar) {
  VehicleLoadConfig cfg;
  cfg.emulate_inertia = true;
  cfg.motor_inertia = 0.0023;
  VehicleLoad load{cfg};
  VehicleModel car{cfg.vehicle};
  car.reset(0.0);
  const double te = 5.0, dt = 1e-4;
  double omega = 0.0, omega_2s = 0.0, car_2s = 0.0;
  for (int k = 0; k < 30000; ++k) {  // 3 s
    if (k == 20000) {
      omega_2s = omega;
      car_2s = motor_speed_from_vehicle(cfg.vehicle, car.speed());
    }
    const auto l = load.step({k * dt, omega}, dt);
    omega += (te - l.load_torque) / cfg.motor_inertia * dt;  // bench shaft, explicit Euler
    car.step({k * dt, te}, dt);
  }
  const double omega_car = motor_speed_from_vehicle(cfg.vehicle, car.speed());
  ASSERT_GT(omega_car, 5.0);  // about 3.05 rad/s^2 * 3 s
  // After the filter's transient the acceleration is the car's (last second, 1 %).
  EXPECT_NEAR(omega - omega_2s, omega_car - car_2s, 0.01 * (omega_car - car_2s));
  // The filter lag lets the light rotor run ahead at the start by about a * tau
  // (continuous analysis of J s w + J_x s w / (tau s + 1) = Te): 3.1 rad/s^2 * 0.1 s.
  const double a_car = omega_car / 3.0;
  EXPECT_GT(omega - omega_car, 0.0);
  EXPECT_LT(omega - omega_car, 1.2 * a_car * cfg.acceleration_filter_time_constant);
  // Without emulation the same torque spins the bare motor far faster.
  VehicleLoad bare{VehicleLoadConfig{}};
  double w = 0.0;
  for (int k = 0; k < 1000; ++k) w += (te - bare.step({k * dt, w}, dt).load_torque) / 0.0023 * dt;
  EXPECT_GT(w, 10.0 * omega_car);
}

TEST(VehicleLoad, SuppliedAccelerationIsUsedAndMotorInertiaSubtracted) {
  VehicleLoadConfig cfg;
  cfg.emulate_inertia = true;
  VehicleLoad load{cfg};
  VehicleLoad::Input in{0.0, 50.0, 10.0};
  const auto out = load.step(in, 1e-3);
  EXPECT_DOUBLE_EQ(out.motor_acceleration, 10.0);
  // Accelerating the car: J_veh/eta * a - J_motor * a on top of the road load.
  const double j_veh = cfg.vehicle.equivalent_inertia();
  EXPECT_NEAR(out.inertia_torque, (j_veh / 0.95 - 0.0023) * 10.0, 1e-9);
  EXPECT_NEAR(out.load_torque, out.road_torque + out.inertia_torque, 1e-12);
}
