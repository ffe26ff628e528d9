#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/pwm_modulator.hpp"
#include "drivebench/core/vf_controller.hpp"

using namespace drivebench::core;

TEST(VfLaw, BoostSlopeAndLimit) {
  const MotorParameters m;
  const double slope = std::sqrt(2.0) * 230.0 / (kTwoPi * 50.0);
  VfLaw law{15.0, slope, 300.0};
  EXPECT_DOUBLE_EQ(law(0.0), 15.0);
  EXPECT_NEAR(law(100.0), 15.0 + slope * 100.0, 1e-12);
  EXPECT_NEAR(law(-100.0), law(100.0), 1e-12);  // |omega_s|
  EXPECT_DOUBLE_EQ(law(kTwoPi * 50.0), 300.0);  // 15 + 325 V clipped
  EXPECT_NEAR(slope, m.rated_flux(), 1e-12);
}

TEST(VfController, CommandedAmplitudeFollowsTheLaw) {
  ControllerConfig cfg;
  cfg.vf.kp = 0.0;
  cfg.vf.ki = 0.0;  // slip stays 0: omega_s = p * feedback
  VfController c(cfg, MotorParameters{});
  ControllerInput in;
  in.speed_feedback = 100.0;
  in.speed_reference = 100.0;
  const auto out = c.step(in, 1e-4);
  EXPECT_TRUE(out.command.enable);
  EXPECT_EQ(out.command.kind, InverterCommand::Kind::Duty);
  EXPECT_DOUBLE_EQ(out.omega_s, 200.0);
  const double slope = std::sqrt(2.0) * 230.0 / (kTwoPi * 50.0);
  EXPECT_NEAR(out.voltage_amplitude, 15.0 + slope * 200.0, 1e-9);
  const AlphaBeta v = clarke(phase_voltages_from_duty(out.command.duty, in.v_dc));
  EXPECT_NEAR(v.norm(), out.voltage_amplitude, 1e-9);
  // At 60 Hz electrical the amplitude is limited to Vdc/sqrt(3).
  in.speed_feedback = in.speed_reference = kTwoPi * 60.0 / 2.0;
  EXPECT_NEAR(c.step(in, 1e-4).voltage_amplitude, 560.0 / kSqrt3, 1e-9);
  cfg.vf.max_voltage = 200.0;
  VfController limited(cfg, MotorParameters{});
  EXPECT_DOUBLE_EQ(limited.step(in, 1e-4).voltage_amplitude, 200.0);
}

TEST(VfController, SlipIsClampedToTheMotorDerivedLimit) {
  const MotorParameters m;
  ControllerConfig cfg;
  VfController c(cfg, m);
  const double rated_slip = kTwoPi * 50.0 - 2.0 * m.rated_speed;
  EXPECT_NEAR(c.max_slip_pulsation(), 1.5 * rated_slip, 1e-9);
  EXPECT_LT(c.max_slip_pulsation(), m.Rr / (m.sigma() * m.Lr));  // below breakdown slip
  ControllerInput in;
  in.speed_reference = 150.0;
  for (int k = 0; k < 100; ++k) EXPECT_LE(c.step(in, 1e-4).slip_pulsation, c.max_slip_pulsation());
  EXPECT_DOUBLE_EQ(c.step(in, 1e-4).slip_pulsation, c.max_slip_pulsation());
  in.speed_reference = -150.0;
  c.reset();
  EXPECT_DOUBLE_EQ(c.step(in, 1e-4).slip_pulsation, -c.max_slip_pulsation());
}

TEST(VfController, PhaseSequenceFollowsTheSignOfOmegaS) {
  ControllerConfig cfg;
  cfg.vf.kp = cfg.vf.ki = 0.0;
  for (double sign : {1.0, -1.0}) {
    VfController c(cfg, MotorParameters{});
    ControllerInput in;
    in.speed_feedback = in.speed_reference = sign * 50.0;
    AlphaBeta prev = clarke(phase_voltages_from_duty(c.step(in, 1e-4).command.duty, in.v_dc));
    for (int k = 0; k < 50; ++k) {
      const AlphaBeta v = clarke(phase_voltages_from_duty(c.step(in, 1e-4).command.duty, in.v_dc));
      EXPECT_GT(sign * cross(prev, v), 0.0);
      // Advances by omega_s * dt per period.
      EXPECT_NEAR(std::atan2(cross(prev, v), prev.dot(v)), sign * 100.0 * 1e-4, 1e-9);
      prev = v;
    }
  }
}

TEST(VfController, StopDisablesAndResets) {
  auto c = make_drive_controller(ControllerConfig{}, MotorParameters{});
  ControllerInput in;
  in.speed_reference = 100.0;
  for (int k = 0; k < 100; ++k) c->step(in, 1e-4);
  in.run = false;
  const auto off = c->step(in, 1e-4);
  EXPECT_FALSE(off.command.enable);
  EXPECT_DOUBLE_EQ(off.slip_pulsation, 0.0);
  // After the stop the state is at rest: identical to a fresh controller.
  auto fresh = make_drive_controller(ControllerConfig{}, MotorParameters{});
  in.run = true;
  const auto a = c->step(in, 1e-4), b = fresh->step(in, 1e-4);
  EXPECT_EQ(a.slip_pulsation, b.slip_pulsation);
  EXPECT_EQ(a.command.duty, b.command.duty);
}

TEST(VfController, BitReproducible) {
  auto a = make_drive_controller(ControllerConfig{}, MotorParameters{});
  auto b = make_drive_controller(ControllerConfig{}, MotorParameters{});
  ControllerInput in;
  for (int k = 0; k < 2000; ++k) {
    in.speed_reference = k < 1000 ? 100.0 : -80.0;
    in.speed_feedback = 0.05 * k * std::sin(0.01 * k);
    const auto x = a->step(in, 1e-4), y = b->step(in, 1e-4);
    ASSERT_EQ(x.command.duty, y.command.duty);
    ASSERT_EQ(x.omega_s, y.omega_s);
  }
}

TEST(VfController, RejectsInvalidConfig) {
  ControllerConfig cfg;
  cfg.vf.kp = -1.0;
  EXPECT_THROW(make_drive_controller(cfg, MotorParameters{}), std::invalid_argument);
  cfg = ControllerConfig{};
  cfg.vf.boost_voltage = std::nan("");
  EXPECT_THROW(make_drive_controller(cfg, MotorParameters{}), std::invalid_argument);
  cfg = ControllerConfig{};
  cfg.max_current = 0.0;
  EXPECT_THROW(make_drive_controller(cfg, MotorParameters{}), std::invalid_argument);
  MotorParameters bad;
  bad.Rs = -1.0;
  EXPECT_THROW(make_drive_controller(ControllerConfig{}, bad), std::invalid_argument);
}
