// Cost of one controller step (V/f, DTC) with changing inputs.
#include <benchmark/benchmark.h>

#include <cmath>

#include "drivebench/core/drive_controller.hpp"

using namespace drivebench::core;

namespace {
void run(benchmark::State& state, ControllerConfig::Kind kind, bool adaptive) {
  ControllerConfig cfg;
  cfg.kind = kind;
  cfg.vf.adaptive_slip_limit = adaptive;
  auto c = make_drive_controller(cfg, MotorParameters{});
  ControllerInput in;
  in.speed_reference = 120.0;
  int k = 0;
  for (auto _ : state) {
    const double ph = 0.0314 * k++;
    in.speed_feedback = 110.0 + std::sin(0.001 * k);
    in.i_abc = {2.0 * std::cos(ph), 2.0 * std::cos(ph - 2.094), 2.0 * std::cos(ph + 2.094)};
    benchmark::DoNotOptimize(c->step(in, 1e-4));
  }
}
}  // namespace

static void BM_VfStepAdaptive(benchmark::State& s) { run(s, ControllerConfig::Kind::Vf, true); }
static void BM_VfStepFixedLimit(benchmark::State& s) { run(s, ControllerConfig::Kind::Vf, false); }
static void BM_DtcStep(benchmark::State& s) { run(s, ControllerConfig::Kind::Dtc, true); }
BENCHMARK(BM_VfStepAdaptive);
BENCHMARK(BM_VfStepFixedLimit);
BENCHMARK(BM_DtcStep);
// FOC: after the 0.3 s magnetisation (3000 iterations) every step runs the
// full speed + dq current loops.
static void BM_FocStep(benchmark::State& s) { run(s, ControllerConfig::Kind::Foc, true); }
BENCHMARK(BM_FocStep);
