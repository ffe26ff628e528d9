#include <benchmark/benchmark.h>

#include <cmath>

#include "drivebench/core/drive_cycle.hpp"
#include "drivebench/core/vehicle.hpp"

using namespace drivebench::core;

// One control period of the vehicle as the bench load (road forces + filtered-derivative inertia term).
static void BM_VehicleLoadStep(benchmark::State& state) {
  VehicleLoadConfig c;
  c.emulate_inertia = true;
  VehicleLoad load(c);
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(load.step({t, 100.0 + 10.0 * std::sin(t)}, 1e-4));
    t += 1e-4;
  }
}
BENCHMARK(BM_VehicleLoadStep);

static void BM_VehicleModelStep(benchmark::State& state) {
  VehicleModel car{VehicleParameters{}};
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(car.step({t, 3.0}, 1e-4));
    t += 1e-4;
  }
}
BENCHMARK(BM_VehicleModelStep);

// NEDC lookup (binary search over its ~200 knots) at a sweeping time.
static void BM_NedcSpeedLookup(benchmark::State& state) {
  const auto c = DriveCycle::nedc();
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.speed(t));
    t += 0.0137;
    if (t > 1180.0) t = 0.0;
  }
}
BENCHMARK(BM_NedcSpeedLookup);

static void BM_NedcGenerate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(DriveCycle::nedc());
}
BENCHMARK(BM_NedcGenerate);
