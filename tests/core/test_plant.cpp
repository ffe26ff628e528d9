#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "drivebench/core/inverter.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

constexpr double kDt = 1e-4;  // 10 kHz control period

PlantConfig dol_config() {
  PlantConfig c;
  c.inverter.vdc = 600.0;  // 230 V RMS = 325 V peak needs Vdc > sqrt(3) * 325 V for linear SVPWM
  c.load.kind = LoadModelConfig::Kind::Ideal;
  c.protection.max_current = 40.0;  // a DOL inrush is far above the rated current
  return c;
}

// Duties of an ideal V/f-free 230 V / 50 Hz supply, SVPWM, reference taken at
// the middle of the period so the averaged inverter applies the period mean.
InverterCommand supply_command(double t, double vdc, double v_rms = 230.0, double f = 50.0) {
  const double a = std::sqrt(2.0) * v_rms, th = kTwoPi * f * (t + 0.5 * kDt);
  InverterCommand c;
  c.enable = true;
  c.duty = svpwm_duty(inverse_clarke(AlphaBeta{a * std::cos(th), a * std::sin(th)}), vdc);
  return c;
}

void run(Plant& plant, double seconds, double load, bool enable = true) {
  const long n = std::lround(seconds / kDt);
  for (long k = 0; k < n; ++k) {
    PlantInput in;
    in.inverter = supply_command(plant.truth().t, plant.config().inverter.vdc);
    in.inverter.enable = enable;
    in.load_torque = load;
    plant.step(in, kDt);
  }
}

}  // namespace

TEST(Plant, RejectsInvalidConfig) {
  PlantConfig c;
  c.substeps = 0;
  EXPECT_THROW(Plant{c}, std::invalid_argument);
  c = PlantConfig{};
  c.motor.M = 1.0;  // M^2 > Ls Lr
  try {
    Plant p{c};
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("M^2"), std::string::npos) << e.what();
  }
  c = PlantConfig{};
  c.encoder.pulses_per_rev = 0;
  EXPECT_THROW(Plant{c}, std::invalid_argument);
  c = PlantConfig{};
  c.inverter.vdc = -1.0;
  EXPECT_THROW(Plant{c}, std::invalid_argument);
}

TEST(Plant, DirectOnLineStartThroughAveragedInverter) {
  Plant plant(dol_config());
  run(plant, 1.0, 0.0);
  const auto tr = plant.truth();
  const double w_sync = kTwoPi * 50.0 / 2.0;
  EXPECT_TRUE(tr.inverter_enabled);
  EXPECT_EQ(plant.measure().faults, 0u);
  EXPECT_LT(tr.omega_m, w_sync);
  EXPECT_GT(tr.omega_m, 0.99 * w_sync);
  EXPECT_NEAR(tr.t, 1.0, 1e-9);
  // Applied voltage magnitude is the supply peak.
  EXPECT_NEAR(tr.v_s.norm(), std::sqrt(2.0) * 230.0, 0.5);
  // Measurements are the (ideal) sensors of the same state.
  const auto m = plant.measure();
  EXPECT_NEAR((m.i_abc - inverse_clarke(tr.i_s)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.encoder_speed, tr.omega_m, 0.5);
  EXPECT_EQ(m.encoder_count, static_cast<std::int64_t>(std::floor(tr.theta_m * 4.0 * 4096 / kTwoPi)));
}

TEST(Plant, BitForBitReproducible) {
  Plant a(dol_config()), b(dol_config());
  run(a, 0.2, 1.0);
  run(b, 0.2, 1.0);
  const auto ta = a.truth(), tb = b.truth();
  EXPECT_EQ(std::memcmp(&ta.omega_m, &tb.omega_m, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(ta.psi_s.data(), tb.psi_s.data(), 2 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(ta.psi_r.data(), tb.psi_r.data(), 2 * sizeof(double)), 0);
  // reset() restores the initial state exactly, so a rerun is identical too.
  a.reset();
  run(a, 0.2, 1.0);
  const auto ta2 = a.truth();
  EXPECT_EQ(std::memcmp(&ta2.omega_m, &tb.omega_m, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&ta2.theta_m, &tb.theta_m, sizeof(double)), 0);
}

TEST(Plant, PowderBrakeNeverAssistsRotation) {
  PlantConfig c = dol_config();
  c.load.kind = LoadModelConfig::Kind::PowderBrake;
  c.load.max_torque = 3.0;
  Plant plant(c);
  run(plant, 0.6, 1.0);  // spin up against 1 N m
  ASSERT_GT(plant.truth().omega_m, 100.0);
  // Inverter off, brake demand above the bound: it must stop the shaft and
  // then hold it at exactly zero, never pushing it backwards.
  double prev = plant.truth().omega_m;
  for (int k = 0; k < 5000; ++k) {
    PlantInput in;
    in.load_torque = -8.0;  // sign ignored, magnitude bounded to 3 N m
    plant.step(in, kDt);
    const auto tr = plant.truth();
    EXPECT_GE(tr.t_load * tr.omega_m, 0.0) << "brake power must be absorbed, step " << k;
    EXPECT_LE(std::fabs(tr.t_load), 3.0 + 1e-12);
    EXPECT_GE(tr.omega_m, 0.0) << "step " << k;
    EXPECT_LE(tr.omega_m, prev);
    prev = tr.omega_m;
  }
  EXPECT_EQ(plant.truth().omega_m, 0.0);
  EXPECT_EQ(plant.truth().t_load, 0.0);  // nothing to hold against
}

TEST(Plant, PowderBrakeHoldsAgainstWeakDriveTorque) {
  PlantConfig c = dol_config();
  c.load.kind = LoadModelConfig::Kind::PowderBrake;
  c.load.time_constant = 0.0;
  Plant plant(c);
  // 20 V at 50 Hz gives well under 1 N m of starting torque; 5 N m of brake holds it.
  const long n = 3000;
  for (long k = 0; k < n; ++k) {
    PlantInput in;
    in.inverter = supply_command(plant.truth().t, c.inverter.vdc, 20.0);
    in.load_torque = 5.0;
    plant.step(in, kDt);
    ASSERT_EQ(plant.truth().omega_m, 0.0) << "step " << k;
  }
  const auto tr = plant.truth();
  EXPECT_GT(std::fabs(tr.te), 0.01);
  EXPECT_NEAR(tr.t_load, tr.te, std::fabs(tr.te) * 0.2);  // the hold torque tracks Te (sub-step lag)
}

TEST(Plant, PowderBrakeFollowsDemandWithLag) {
  PlantConfig c = dol_config();
  c.load.kind = LoadModelConfig::Kind::PowderBrake;
  c.load.time_constant = 0.01;
  Plant plant(c);
  run(plant, 0.5, 0.0);
  ASSERT_GT(plant.truth().omega_m, 100.0);
  run(plant, 0.01, 2.0);  // one time constant after a 2 N m step
  EXPECT_NEAR(plant.truth().t_load, 2.0 * (1.0 - std::exp(-1.0)), 0.01);
  run(plant, 0.09, 2.0);
  EXPECT_NEAR(plant.truth().t_load, 2.0, 0.001);
  run(plant, 0.05, 50.0);  // bounded by max_torque
  EXPECT_LE(plant.truth().t_load, c.load.max_torque);
}

TEST(Plant, OverSpeedTripDisablesAndMotorCoasts) {
  PlantConfig c = dol_config();
  c.protection.max_speed = 100.0;
  Plant plant(c);
  run(plant, 0.6, 0.0);
  auto m = plant.measure();
  ASSERT_TRUE(m.faults & kFaultOverSpeed);
  EXPECT_FALSE(m.inverter_enabled);
  EXPECT_LT(plant.truth().i_s.norm(), 1e-9);
  EXPECT_EQ(plant.truth().te, 0.0);
  // Coasting on friction only: exp(-Cf t / J) after the trip, while enable
  // requests keep arriving (latched: they do nothing).
  const double w0 = plant.truth().omega_m;
  run(plant, 0.1, 0.0);
  EXPECT_NEAR(plant.truth().omega_m, w0 * std::exp(-0.1 * c.motor.Cf / c.motor.J), 1e-6);
  EXPECT_TRUE(plant.measure().faults & kFaultOverSpeed);
  EXPECT_FALSE(plant.measure().inverter_enabled);
  // Below the limit now: a reset re-enables the inverter.
  ASSERT_LT(plant.truth().omega_m, c.protection.max_speed);
  PlantInput in;
  in.inverter = supply_command(plant.truth().t, c.inverter.vdc);
  in.fault_reset = true;
  plant.step(in, kDt);
  EXPECT_EQ(plant.measure().faults, 0u);
  EXPECT_TRUE(plant.measure().inverter_enabled);
}

TEST(Plant, OverCurrentTripLatchesUntilReset) {
  PlantConfig c = dol_config();
  c.protection.max_current = 3.0;  // a DOL start exceeds it at once
  Plant plant(c);
  run(plant, 0.01, 0.0);
  ASSERT_TRUE(plant.measure().faults & kFaultOverCurrent);
  EXPECT_FALSE(plant.measure().inverter_enabled);
  EXPECT_FALSE(plant.truth().inverter_enabled);
  EXPECT_LT(plant.measure().i_abc.cwiseAbs().maxCoeff(), 1e-9);
  run(plant, 0.01, 0.0);
  EXPECT_FALSE(plant.measure().inverter_enabled);
  // A reset with a harmless command (enabled, all legs at 0.5: zero voltage) re-enables.
  PlantInput in;
  in.inverter.enable = true;
  in.fault_reset = true;
  plant.step(in, kDt);
  EXPECT_EQ(plant.measure().faults, 0u);
  EXPECT_TRUE(plant.measure().inverter_enabled);
}

TEST(Plant, BadCommandsAreRejectedNeverIntegrated) {
  Plant plant(dol_config());
  run(plant, 0.05, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Abc& d : {Abc(nan, 0.5, 0.5), Abc(0.5, 1.5, 0.5), Abc(0.5, 0.5, -0.1),
                       Abc(std::numeric_limits<double>::infinity(), 0.5, 0.5)}) {
    PlantInput in;
    in.inverter.enable = true;
    in.inverter.duty = d;
    plant.step(in, kDt);
    EXPECT_TRUE(plant.measure().faults & kFaultBadCommand);
    EXPECT_FALSE(plant.measure().inverter_enabled);
    EXPECT_TRUE(std::isfinite(plant.truth().omega_m));
    EXPECT_TRUE(plant.truth().psi_s.allFinite());
  }
  PlantInput sw;
  sw.inverter.enable = true;
  sw.inverter.kind = InverterCommand::Kind::Switching;
  sw.inverter.switches = {1, 2, 0};
  plant.step(sw, kDt);
  EXPECT_EQ(plant.truth().rejected_commands, 5u);
  EXPECT_FALSE(plant.truth().inverter_enabled);
}

TEST(Plant, CommandTimeoutDisablesAfterLimit) {
  PlantConfig c = dol_config();
  c.protection.command_timeout_steps = 5;
  Plant plant(c);
  run(plant, 0.05, 0.0);
  PlantInput missing;
  missing.command_fresh = false;
  for (int k = 0; k < 4; ++k) {
    plant.step(missing, kDt);
    EXPECT_TRUE(plant.measure().inverter_enabled) << "holds the last command, miss " << k + 1;
  }
  plant.step(missing, kDt);
  EXPECT_TRUE(plant.measure().faults & kFaultCommandTimeout);
  EXPECT_FALSE(plant.measure().inverter_enabled);
  EXPECT_EQ(plant.truth().missed_commands, 5u);
}

TEST(Plant, SwitchingStatesGiveSixStepLevels) {
  PlantConfig c = dol_config();
  c.inverter.model = InverterConfig::Model::Switching;
  Plant plant(c);
  PlantInput in;
  in.inverter.enable = true;
  in.inverter.kind = InverterCommand::Kind::Switching;
  in.inverter.switches = {1, 0, 0};  // V1
  plant.step(in, kDt);
  const double vdc = c.inverter.vdc;
  EXPECT_NEAR(plant.measure().v_abc[0], 2.0 / 3.0 * vdc, 1e-9);
  EXPECT_NEAR(plant.measure().v_abc[1], -1.0 / 3.0 * vdc, 1e-9);
  in.inverter.switches = {1, 1, 0};  // V2
  plant.step(in, kDt);
  EXPECT_NEAR(plant.measure().v_abc[0], 1.0 / 3.0 * vdc, 1e-9);
  EXPECT_NEAR(plant.measure().v_abc[2], -2.0 / 3.0 * vdc, 1e-9);
  EXPECT_NEAR(plant.truth().v_s.norm(), 2.0 / 3.0 * vdc, 1e-9);
}

TEST(Plant, ImposedSpeedHoldsTheShaft) {
  PlantConfig c = dol_config();
  c.mechanics.imposed_speed = true;
  Plant plant(c);
  const double w = rpm_to_rad_s(1000.0);
  for (int k = 0; k < 3000; ++k) {
    PlantInput in;
    in.inverter = supply_command(plant.truth().t, c.inverter.vdc);
    in.imposed_speed = w;
    plant.step(in, kDt);
  }
  EXPECT_EQ(plant.truth().omega_m, w);
  EXPECT_NEAR(plant.truth().theta_m, w * 0.3, 1e-9);
  EXPECT_GT(plant.truth().te, 1.0);
  EXPECT_NEAR(plant.truth().t_load, plant.truth().te - c.motor.Cf * w, 1e-6);
}
