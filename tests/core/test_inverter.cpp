#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/inverter.hpp"

using namespace drivebench::core;

namespace {

InverterCommand duty_command(const Abc& d) {
  InverterCommand c;
  c.enable = true;
  c.duty = d;
  return c;
}

// Fundamental (peak, phase) of phase a over one 50 Hz period: the duty is
// updated every control period from the reference at the period's middle and
// the PWM is resolved with `sub` sub-steps per period.
std::pair<double, double> fundamental(InverterConfig::Model model, bool svpwm, double v_peak, int sub) {
  InverterConfig c;
  c.model = model;
  Inverter inv(c);
  const double f = 50.0, T = 1e-4, h = T / sub;
  const int periods = static_cast<int>(std::lround(1.0 / (f * T)));
  double re = 0.0, im = 0.0;
  for (int k = 0; k < periods; ++k) {
    const double tk = k * T, th = kTwoPi * f * (tk + 0.5 * T);
    const Abc v_ref = inverse_clarke(AlphaBeta{v_peak * std::cos(th), v_peak * std::sin(th)});
    inv.latch(duty_command(svpwm ? svpwm_duty(v_ref, c.vdc) : sine_pwm_duty(v_ref, c.vdc)), tk);
    for (int j = 0; j < sub; ++j) {
      const double t = tk + j * h;
      const double va = inv.phase_voltages(t, h, Abc::Zero())[0];
      // Exact integral of cos/sin over the sub-step of the sub-step mean.
      const double w = kTwoPi * f;
      re += va * (std::sin(w * (t + h)) - std::sin(w * t)) / w;
      im += va * (-std::cos(w * (t + h)) + std::cos(w * t)) / w;
    }
  }
  re *= 2.0 * f;
  im *= 2.0 * f;
  return {std::hypot(re, im), std::atan2(im, re)};
}

}  // namespace

TEST(Inverter, RejectsInvalidConfig) {
  InverterConfig c;
  c.vdc = 0.0;
  EXPECT_THROW(Inverter{c}, std::invalid_argument);
  c = InverterConfig{};
  c.dead_time = 60e-6;  // more than half a 10 kHz carrier period
  EXPECT_THROW(Inverter{c}, std::invalid_argument);
}

TEST(Inverter, CarrierPeriodAverageEqualsAveragedModel) {
  InverterConfig avg;
  InverterConfig pwm;
  pwm.model = InverterConfig::Model::CarrierPwm;
  Inverter a(avg), p(pwm);
  const auto cmd = duty_command(Abc(0.83, 0.31, 0.07));
  a.latch(cmd, 0.0);
  p.latch(cmd, 0.0);
  const Abc va = a.phase_voltages(0.0, 1e-4, Abc::Zero());
  // The carrier PWM resolved at 7 unequal-looking sub-steps sums to the same period mean.
  Abc sum = Abc::Zero();
  const int sub = 7;
  for (int j = 0; j < sub; ++j) sum += p.phase_voltages(j * 1e-4 / sub, 1e-4 / sub, Abc::Zero());
  EXPECT_NEAR((sum / sub - va).norm(), 0.0, 1e-9);
  // Within a sub-step the PWM is not flat: the first 1/7 of a centre-aligned
  // period has the legs with duty < 5/7 low, so the voltages differ from the mean.
  EXPECT_GT((p.phase_voltages(0.0, 1e-4 / sub, Abc::Zero()) - va).norm(), 10.0);
}

TEST(Inverter, SinePwmFundamentalInLinearRange) {
  for (int sub : {4, 10}) {
    const auto [amp, phase] = fundamental(InverterConfig::Model::CarrierPwm, false, 250.0, sub);
    EXPECT_NEAR(amp, 250.0, 0.005 * 250.0) << sub << " sub-steps";
    EXPECT_NEAR(phase, 0.0, 0.01);
  }
}

TEST(Inverter, SvpwmFundamentalUpToLinearLimit) {
  const double v_max = 560.0 / std::sqrt(3.0) * 0.999;
  const auto [amp, phase] = fundamental(InverterConfig::Model::CarrierPwm, true, v_max, 8);
  EXPECT_NEAR(amp, v_max, 0.005 * v_max);
  EXPECT_NEAR(phase, 0.0, 0.01);
  // Sine PWM cannot reach that amplitude: it clips.
  const auto [amp_sine, ignored] = fundamental(InverterConfig::Model::CarrierPwm, false, v_max, 8);
  EXPECT_LT(amp_sine, 0.99 * v_max);
}

TEST(Inverter, SvpwmAveragedIsExactInLinearRange) {
  InverterConfig c;
  Inverter inv(c);
  const double v = c.vdc / std::sqrt(3.0) * 0.9999;
  for (double th = 0.0; th < kTwoPi; th += 0.1) {
    const AlphaBeta ref(v * std::cos(th), v * std::sin(th));
    inv.latch(duty_command(svpwm_duty(inverse_clarke(ref), c.vdc)), 0.0);
    EXPECT_NEAR((clarke(inv.phase_voltages(0.0, 1e-4, Abc::Zero())) - ref).norm(), 0.0, 1e-9);
  }
}

TEST(Inverter, DeadTimeReducesVoltageAgainstTheCurrent) {
  for (auto model : {InverterConfig::Model::Averaged, InverterConfig::Model::CarrierPwm}) {
    InverterConfig c;
    c.model = model;
    c.dead_time = 2e-6;
    Inverter inv(c);
    inv.latch(duty_command(Abc::Constant(0.5)), 0.0);
    const Abc i(2.0, -1.0, -1.0);
    Abc sum = Abc::Zero();
    for (int j = 0; j < 4; ++j) sum += inv.phase_voltages(j * 25e-6, 25e-6, i);
    const Abc v = sum / 4.0;
    // Leg a loses td fc Vdc, legs b and c gain it: v_an = -2/3 * 2 td fc Vdc.
    const double dv = c.dead_time * c.carrier_frequency * c.vdc;
    EXPECT_NEAR(v[0], -2.0 / 3.0 * 2.0 * dv, 1e-9) << int(model);
    EXPECT_NEAR(v[1], 2.0 / 3.0 * dv, 1e-9) << int(model);
  }
}

TEST(Inverter, DeviceDropOpposesTheCurrent) {
  InverterConfig c;
  c.device_drop = 1.5;
  Inverter inv(c);
  InverterCommand cmd;
  cmd.enable = true;
  cmd.kind = InverterCommand::Kind::Switching;
  cmd.switches = {1, 0, 0};
  inv.latch(cmd, 0.0);
  const Abc v = inv.phase_voltages(0.0, 1e-4, Abc(3.0, -1.5, -1.5));
  // Legs: Vdc - 1.5, +1.5, +1.5 -> v_an = 2/3 (Vdc - 3).
  EXPECT_NEAR(v[0], 2.0 / 3.0 * (c.vdc - 3.0), 1e-9);
}

TEST(Inverter, ValidatesCommands) {
  InverterCommand c;
  EXPECT_TRUE(Inverter::valid(c));
  c.duty[1] = 1.0000001;
  EXPECT_FALSE(Inverter::valid(c));
  c = InverterCommand{};
  c.kind = InverterCommand::Kind::Switching;
  c.switches = {0, 1, 1};
  EXPECT_TRUE(Inverter::valid(c));
  c.switches = {0, 1, 7};
  EXPECT_FALSE(Inverter::valid(c));
  c.kind = static_cast<InverterCommand::Kind>(9);
  EXPECT_FALSE(Inverter::valid(c));
}
