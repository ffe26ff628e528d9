// ns per sample of the speed estimators (10 kHz, 50 Hz distorted current).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "drivebench/core/mesogi_fll.hpp"
#include "drivebench/core/sogi.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

namespace {
constexpr double kDt = 1e-4;

/// One period's worth of three-phase samples is replayed so signal generation is not timed.
std::vector<EstimatorInput> inputs() {
  std::vector<EstimatorInput> v(200);
  for (std::size_t n = 0; n < v.size(); ++n) {
    const double th = kTwoPi * 50.0 * static_cast<double>(n) * kDt;
    for (int ph = 0; ph < 3; ++ph) {
      const double a = th - ph * kTwoPi / 3.0;
      v[n].i_abc[ph] = 1.5 * std::cos(a - 0.5) + 0.1 * std::cos(5 * a) + 0.02;
      v[n].v_abc[ph] = 325.0 * std::cos(a);
    }
  }
  return v;
}

void run_estimator(benchmark::State& state, EstimatorConfig::Kind kind) {
  EstimatorConfig c;
  c.kind = kind;
  auto est = make_speed_estimator(c, MotorParameters{});
  const auto in = inputs();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(est->step(in[n], kDt));
    n = n + 1 == in.size() ? 0 : n + 1;
  }
  state.SetItemsProcessed(state.iterations());
}
}  // namespace

static void BM_SogiFll(benchmark::State& state) {
  SogiFll fll;
  const auto in = inputs();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fll.step(in[n].i_abc[0], kDt));
    n = n + 1 == in.size() ? 0 : n + 1;
  }
}
BENCHMARK(BM_SogiFll);

static void BM_MesogiFll(benchmark::State& state) {
  MesogiFll fll;
  const auto in = inputs();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fll.step(in[n].i_abc[0], kDt));
    n = n + 1 == in.size() ? 0 : n + 1;
  }
}
BENCHMARK(BM_MesogiFll);

static void BM_EstimatorSogiFll(benchmark::State& state) { run_estimator(state, EstimatorConfig::Kind::SogiFll); }
BENCHMARK(BM_EstimatorSogiFll);
static void BM_EstimatorMesogiFll(benchmark::State& state) { run_estimator(state, EstimatorConfig::Kind::MesogiFll); }
BENCHMARK(BM_EstimatorMesogiFll);
static void BM_EstimatorMras(benchmark::State& state) { run_estimator(state, EstimatorConfig::Kind::Mras); }
BENCHMARK(BM_EstimatorMras);
