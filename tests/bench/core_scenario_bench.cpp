#include <benchmark/benchmark.h>

#include "drivebench/core/scenario_player.hpp"

using namespace drivebench::core;

static void BM_ScenarioPlayerStep(benchmark::State& state) {
  ScenarioPlayerConfig c;
  c.speed_reference.kind = ProfileSpec::Kind::Steps;
  c.speed_reference.points = {{0.0, 100.0}, {2.0, 140.0}, {4.0, 90.0}};
  ScenarioPlayer p(c);
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.step({t, 0.0}, 1e-4));
    t += 1e-4;
  }
}
BENCHMARK(BM_ScenarioPlayerStep);
