// Real-time practice: after construction and a warm-up, one control
// step of every loop algorithm -- plant, estimators, controllers, scenario
// player -- performs no heap allocation (tests/common/allocation_counter.hpp).
#include <gtest/gtest.h>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/scenario_player.hpp"
#include "drivebench/core/speed_estimator.hpp"
#include "../common/allocation_counter.hpp"

using namespace drivebench::core;

namespace {

struct Loop {
  InverterConfig::Model inverter;
  EstimatorConfig::Kind estimator;
  ControllerConfig::Kind controller;
  bool sensor_noise;
};

/// Allocations during `steps` closed-loop steps after a warm-up of 200.
long allocations_in_loop(const Loop& l, int steps) {
  const MotorParameters motor;
  PlantConfig pc;
  pc.motor = motor;
  pc.inverter.model = l.inverter;
  if (l.sensor_noise)
    for (auto& c : pc.sensors.current) c = {0.01, 0.0, 0.02, 12, 20.0, 2000.0};
  Plant plant(pc);
  EstimatorConfig ec;
  ec.kind = l.estimator;
  auto estimator = make_speed_estimator(ec, motor);
  ControllerConfig cc;
  cc.kind = l.controller;
  auto controller = make_drive_controller(cc, motor);
  ScenarioPlayerConfig sp;
  sp.speed_reference.kind = ProfileSpec::Kind::Steps;
  sp.speed_reference.points = {{0.0, 100.0}, {0.01, 120.0}, {0.5, 80.0}};
  sp.load_torque.kind = ProfileSpec::Kind::Steps;
  sp.load_torque.points = {{0.0, 0.5}, {0.3, 1.5}};
  ScenarioPlayer player(sp);
  const double dt = 1e-4;
  double reference = 0.0, load = 0.0;
  auto step = [&](int k) {
    const PlantMeasurement m = plant.measure();
    const EstimatorInput ei = estimator_input(m, reference);
    const EstimatorOutput e = estimator->step(ei, dt);
    const ScenarioOutput s = player.step({k * dt, m.encoder_speed}, dt);
    const ControllerInput ci = controller_input(m, reference, l.estimator == EstimatorConfig::Kind::Mras ? e.omega_m : m.encoder_speed);
    const ControllerOutput c = controller->step(ci, dt);
    PlantInput pi;
    pi.inverter = c.command;
    pi.load_torque = load;
    plant.step(pi, dt);
    reference = s.speed_reference;
    load = s.load_torque;
  };
  for (int k = 0; k < 200; ++k) step(k);
  return drivebench::test::allocations_in([&] {
    for (int k = 200; k < 200 + steps; ++k) step(k);
  });
}

}  // namespace

TEST(NoAllocation, CounterSeesAnAllocation) {
  // The hook works: a deliberate allocation inside the window is counted.
  int* p = nullptr;
  EXPECT_EQ(drivebench::test::allocations_in([&] { p = new int(3); }), 1);
  delete p;
}

TEST(NoAllocation, VfWithSogiFllOnTheAveragedInverter) {
  EXPECT_EQ(allocations_in_loop({InverterConfig::Model::Averaged, EstimatorConfig::Kind::SogiFll, ControllerConfig::Kind::Vf, true}, 10000), 0);
}

TEST(NoAllocation, DtcWithMesogiFllOnTheSwitchingInverter) {
  EXPECT_EQ(allocations_in_loop({InverterConfig::Model::Switching, EstimatorConfig::Kind::MesogiFll, ControllerConfig::Kind::Dtc, true}, 10000), 0);
}

TEST(NoAllocation, FocWithMrasOnTheCarrierPwmInverter) {
  EXPECT_EQ(allocations_in_loop({InverterConfig::Model::CarrierPwm, EstimatorConfig::Kind::Mras, ControllerConfig::Kind::Foc, false}, 10000), 0);
}
