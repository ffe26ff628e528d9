// Plant emulator throughput: RK4 sub-steps of the motor model and whole
// plant steps per control period (items/s = sub-steps or periods per second).
#include <benchmark/benchmark.h>

#include <cmath>

#include "drivebench/core/induction_motor.hpp"
#include "drivebench/core/inverter.hpp"
#include "drivebench/core/motor_dq_model.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

// A 50 Hz supply vector rotated by a fixed increment (no trig in the loop).
struct RotatingVoltage {
  AlphaBeta v{325.0, 0.0};
  double c = std::cos(kTwoPi * 50.0 * 25e-6), s = std::sin(kTwoPi * 50.0 * 25e-6);
  const AlphaBeta& next() {
    v = AlphaBeta(c * v[0] - s * v[1], s * v[0] + c * v[1]);
    return v;
  }
};

void BM_InductionMotorRk4Substep(benchmark::State& state) {
  InductionMotor m{MotorParameters{}};
  RotatingVoltage u;
  for (auto _ : state) {
    m.integrate(u.next(), 1.0, 25e-6);
    benchmark::DoNotOptimize(m.state());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InductionMotorRk4Substep);

void BM_MotorDqRk4Substep(benchmark::State& state) {
  MotorDqModel m{MotorParameters{}};
  for (auto _ : state) {
    m.integrate(Dq(325.0, 0.0), kTwoPi * 50.0, 1.0, 25e-6);
    benchmark::DoNotOptimize(m.state());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MotorDqRk4Substep);

// One control period of 100 us, 4 sub-steps, SVPWM duties of a 50 Hz supply
// precomputed for one electrical period (200 commands).
void plant_step(benchmark::State& state, InverterConfig::Model model, LoadModelConfig::Kind load) {
  PlantConfig c;
  c.inverter.vdc = 600.0;
  c.inverter.model = model;
  c.load.kind = load;
  c.protection.max_current = 50.0;
  Plant plant{c};
  std::vector<PlantInput> inputs(200);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const double th = kTwoPi * 50.0 * (k + 0.5) * 1e-4;
    inputs[k].inverter.enable = true;
    inputs[k].inverter.duty = svpwm_duty(inverse_clarke(AlphaBeta(325.0 * std::cos(th), 325.0 * std::sin(th))), c.inverter.vdc);
    inputs[k].load_torque = 1.0;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    plant.step(inputs[k], 1e-4);
    k = k + 1 == inputs.size() ? 0 : k + 1;
    benchmark::DoNotOptimize(plant.measure());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["substeps"] = c.substeps;
}

void BM_PlantStepAveragedIdealLoad(benchmark::State& s) {
  plant_step(s, InverterConfig::Model::Averaged, LoadModelConfig::Kind::Ideal);
}
void BM_PlantStepAveragedPowderBrake(benchmark::State& s) {
  plant_step(s, InverterConfig::Model::Averaged, LoadModelConfig::Kind::PowderBrake);
}
void BM_PlantStepCarrierPwmPowderBrake(benchmark::State& s) {
  plant_step(s, InverterConfig::Model::CarrierPwm, LoadModelConfig::Kind::PowderBrake);
}
BENCHMARK(BM_PlantStepAveragedIdealLoad);
BENCHMARK(BM_PlantStepAveragedPowderBrake);
BENCHMARK(BM_PlantStepCarrierPwmPowderBrake);

}  // namespace
