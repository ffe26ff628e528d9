#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/inverter.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

constexpr double kDt = 1e-4;

void run_supply(Plant& plant, double seconds, double load, double v_rms = 230.0) {
  const double vdc = plant.config().inverter.vdc, a = std::sqrt(2.0) * v_rms;
  const long n = std::lround(seconds / kDt);
  for (long k = 0; k < n; ++k) {
    const double th = kTwoPi * 50.0 * (plant.truth().t + 0.5 * kDt);
    PlantInput in;
    in.inverter.enable = true;
    in.inverter.duty = svpwm_duty(inverse_clarke(AlphaBeta(a * std::cos(th), a * std::sin(th))), vdc);
    in.load_torque = load;
    plant.step(in, kDt);
  }
}

PlantConfig base() {
  PlantConfig c;
  c.inverter.vdc = 600.0;
  c.load.kind = LoadModelConfig::Kind::Ideal;
  c.protection.max_current = 40.0;
  return c;
}

}  // namespace

// With the PWM resolved at sub-step level the motor sees the carrier ripple
// but settles at the same operating point as with the averaged inverter.
TEST(PlantModes, CarrierPwmReachesTheAveragedOperatingPoint) {
  PlantConfig avg = base(), pwm = base();
  pwm.inverter.model = InverterConfig::Model::CarrierPwm;
  pwm.substeps = 8;
  avg.substeps = 8;
  Plant a{avg}, p{pwm};
  run_supply(a, 0.8, 2.0);
  run_supply(p, 0.8, 2.0);
  EXPECT_NEAR(p.truth().omega_m, a.truth().omega_m, 0.05);
  const double w_ec = EquivalentCircuit{avg.motor}.speed_for_load(230.0, 50.0, 2.0);
  EXPECT_NEAR(rad_s_to_rpm(a.truth().omega_m), rad_s_to_rpm(w_ec), 1.0);
  // Sampling at the carrier period boundary (middle of the zero vector) sees
  // the mean current of a centre-aligned PWM: almost no ripple there.
  EXPECT_LT((p.truth().i_s - a.truth().i_s).norm(), 1e-3);
  // With a carrier asynchronous to the sampling the ripple shows up.
  PlantConfig async = pwm;
  async.inverter.carrier_frequency = 7000.0;
  Plant q{async};
  run_supply(q, 0.8, 2.0);
  EXPECT_NEAR(q.truth().omega_m, a.truth().omega_m, 0.2);
  EXPECT_GT((q.truth().i_s - a.truth().i_s).norm(), 5e-3);
}

TEST(PlantModes, ReflectedInertiaSlowsTheStart) {
  PlantConfig heavy = base();
  heavy.mechanics.reflected_inertia = 3.0 * heavy.motor.J;
  Plant light{base()}, loaded{heavy};
  run_supply(light, 0.02, 0.0);
  run_supply(loaded, 0.02, 0.0);
  // Early in the start the torque barely depends on the speed: omega ~ 1/J.
  EXPECT_NEAR(loaded.truth().omega_m / light.truth().omega_m, 0.25, 0.01);
  PlantConfig bad = base();
  bad.mechanics.reflected_inertia = -1.0;
  EXPECT_THROW(Plant{bad}, std::invalid_argument);
}

TEST(PlantModes, DynamometerModeMatchesTheEquivalentCircuit) {
  PlantConfig c = base();
  c.mechanics.imposed_speed = true;
  Plant plant{c};
  const double w = rpm_to_rad_s(1420.0);
  const long n = std::lround(0.8 / kDt);
  const double a = std::sqrt(2.0) * 230.0;
  double te_mean = 0.0;
  for (long k = 0; k < n; ++k) {
    const double th = kTwoPi * 50.0 * (plant.truth().t + 0.5 * kDt);
    PlantInput in;
    in.inverter.enable = true;
    in.inverter.duty = svpwm_duty(inverse_clarke(AlphaBeta(a * std::cos(th), a * std::sin(th))), c.inverter.vdc);
    in.imposed_speed = w;
    plant.step(in, kDt);
    if (k >= n - 200) te_mean += plant.truth().te / 200.0;
  }
  const auto op = EquivalentCircuit{c.motor}.at_speed(230.0, 50.0, w);
  // The averaged inverter holds the voltage over each 100 us period: small extra error.
  EXPECT_NEAR(te_mean, op.torque, 0.01 * op.torque);
  EXPECT_NEAR(plant.truth().i_s.norm() / std::sqrt(2.0), op.current_rms, 0.01 * op.current_rms);
}

TEST(PlantModes, EncoderSpeedResolutionAtConstantSpeed) {
  PlantConfig c = base();
  c.mechanics.imposed_speed = true;
  Plant plant{c};
  const double w = 123.456;
  for (int k = 0; k < 100; ++k) {
    PlantInput in;
    in.imposed_speed = w;
    plant.step(in, kDt);
  }
  // M-method over 2 ms: quantisation 2 pi / (4 * 4096 * 0.002) = 0.19 rad/s.
  const double q = kTwoPi / (4.0 * 4096 * 0.002);
  EXPECT_NEAR(plant.measure().encoder_speed, w, q);
  EXPECT_NE(plant.measure().encoder_speed, w);  // it is quantised, not the truth
}
