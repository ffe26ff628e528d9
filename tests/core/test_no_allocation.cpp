// Real-time practice (issue 9): after construction and a warm-up, one control
// step of every loop algorithm -- plant, estimators, controllers, scenario
// player -- performs no heap allocation. Counted by replacing the global
// operator new of this test binary; only allocations inside the measured
// window are counted (gtest itself allocates freely outside it).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/scenario_player.hpp"
#include "drivebench/core/speed_estimator.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* counted(std::size_t n, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted(n, 0); }
void* operator new[](std::size_t n) { return counted(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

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
  g_allocations = 0;
  g_counting = true;
  for (int k = 200; k < 200 + steps; ++k) step(k);
  g_counting = false;
  return g_allocations.load();
}

}  // namespace

TEST(NoAllocation, CounterSeesAnAllocation) {
  // The hook works: a deliberate allocation inside the window is counted.
  g_allocations = 0;
  g_counting = true;
  auto* p = new int(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 1);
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
