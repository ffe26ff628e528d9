// The automatic identification run against the emulated plant: the run sees
// only the measurements (noisy, 12-bit) and the nameplate, and must find the
// plant's equivalent circuit and mechanics.
#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/commissioning.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

MotorParameters fir() {
  MotorParameters m;
  m.name = "thesis-fir";
  m.Rs = 11.95;
  m.Rr = 10.45;
  m.Ls = m.Lr = 0.69;
  m.M = 0.64;
  return m;
}

MotorParameters irs() {
  MotorParameters m;
  m.name = "thesis-irs";
  m.Rs = 11.89;
  m.Rr = 7.66;
  m.Ls = m.Lr = 0.629;
  m.M = 0.578;
  return m;
}

/// Noise on every channel and 12-bit ADCs over ranges a bench would use.
SensorConfig noisy_12bit() {
  SensorConfig s;
  for (auto& c : s.current) c = {0.0, 0.0, 0.02, 12, 20.0, 0.0};
  for (auto& c : s.voltage) c = {0.0, 0.0, 1.0, 12, 800.0, 0.0};
  s.dc_voltage = {0.0, 0.0, 1.0, 12, 1000.0, 0.0};
  return s;
}

PlantConfig bench(const MotorParameters& m, const SensorConfig& sensors) {
  PlantConfig c;
  c.motor = m;
  c.substeps = 4;
  c.inverter.model = InverterConfig::Model::Averaged;
  c.load.kind = LoadModelConfig::Kind::PowderBrake;
  c.protection.max_current = 12.0;
  c.protection.max_speed = 300.0;
  c.sensors = sensors;
  return c;
}

CommissioningInput input_of(const PlantMeasurement& m, double t) {
  CommissioningInput in;
  in.t = t;
  in.i_abc = m.i_abc;
  in.v_abc = m.v_abc;
  in.v_dc = m.v_dc;
  in.speed = m.encoder_speed;
  in.inverter_enabled = m.inverter_enabled;
  in.faults = m.faults;
  return in;
}

struct Outcome {
  CommissioningRun run;
  double max_standstill_speed = 0.0;  // truth, while the run needs the rotor at rest
  bool plant_enabled_at_end = true;
  double t_end = 0.0;
};

Outcome run_on_plant(const MotorParameters& truth, const CommissioningConfig& cc, double dt = 1e-4,
                     const SensorConfig& sensors = noisy_12bit()) {
  Plant plant(bench(truth, sensors));
  Outcome o{CommissioningRun(cc, dt)};
  const auto max_steps = static_cast<long>(o.run.planned_duration() / dt) + 100;
  long k = 0;
  for (; k < max_steps && !o.run.finished(); ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto out = o.run.step(input_of(plant.measure(), t));
    const auto st = o.run.stage();
    if (st == CommissioningStage::DcTest || st == CommissioningStage::Standstill)
      o.max_standstill_speed = std::max(o.max_standstill_speed, std::fabs(plant.truth().omega_m));
    PlantInput pi;
    pi.inverter = out.inverter;
    pi.load_torque = out.load_torque;
    plant.step(pi, dt);
  }
  o.plant_enabled_at_end = plant.truth().inverter_enabled;
  o.t_end = static_cast<double>(k) * dt;
  return o;
}

CommissioningConfig config_for(const MotorParameters& m) {
  CommissioningConfig c;
  c.nameplate = Nameplate::of(m);
  return c;
}

void expect_within(double identified, double truth, double rel, const char* what) {
  EXPECT_NEAR(identified, truth, rel * truth) << what << ": identified " << identified << ", true " << truth;
}

class CommissioningOnPlant : public ::testing::TestWithParam<int> {};

MotorParameters motor_set(int i) { return i == 0 ? MotorParameters{} : i == 1 ? fir() : irs(); }

}  // namespace

TEST_P(CommissioningOnPlant, RotatingRunFindsEveryParameterWithin3Percent) {
  const MotorParameters truth = motor_set(GetParam());
  auto o = run_on_plant(truth, config_for(truth));
  ASSERT_EQ(o.run.stage(), CommissioningStage::Done) << o.run.abort_reason();
  EXPECT_LT(o.t_end, o.run.planned_duration());
  EXPECT_FALSE(o.plant_enabled_at_end);  // the run ends with the inverter off
  EXPECT_LT(o.max_standstill_speed, 0.05);
  const auto& rec = o.run.record();
  ASSERT_EQ(rec.standstill.size(), 3u);
  ASSERT_EQ(rec.no_load.size(), 4u);
  MotorParameters base;  // J, Cf of the base must not leak into a rotating run's result
  base.J = 1.0;
  base.Cf = 1.0;
  const auto r = evaluate_commissioning(rec, Nameplate::of(truth), base);
  EXPECT_TRUE(r.mechanics_identified);
  expect_within(r.motor.Rs, truth.Rs, 0.03, "Rs");
  expect_within(r.motor.Rr, truth.Rr, 0.03, "Rr");
  expect_within(r.motor.Ls, truth.Ls, 0.03, "Ls");
  expect_within(r.motor.Lr, truth.Lr, 0.03, "Lr");
  expect_within(r.motor.M, truth.M, 0.03, "M");
  expect_within(r.motor.J, truth.J, 0.03, "J");
  expect_within(r.motor.Cf, truth.Cf, 0.03, "Cf");
  EXPECT_LT(r.fit_rms, 0.01);  // the emulator is a T-circuit: it must fit
  EXPECT_EQ(r.motor.pole_pairs, truth.pole_pairs);
  EXPECT_EQ(r.motor.rated_voltage, truth.rated_voltage);
  // The emulator has no iron loss: the split must not invent much of it
  // (a V^2 at rated voltage under 1 W of a ~60 W input).
  EXPECT_LT(std::fabs(r.iron_loss_coefficient) * truth.rated_voltage * truth.rated_voltage, 1.0);
  // The thesis' blocked-rotor approximation differs from the T-fit (it
  // ignores the magnetising branch): reported, not used.
  EXPECT_GT(std::fabs((r.Req - r.Rs) - truth.Rr) / truth.Rr, 0.05);
}

INSTANTIATE_TEST_SUITE_P(ThesisSets, CommissioningOnPlant, ::testing::Values(0, 1, 2),
                         [](const auto& info) { return std::string(info.param == 0 ? "classic" : info.param == 1 ? "fir" : "irs"); });

TEST(Commissioning, StandstillRunIdentifiesTheCircuitWithoutTurningTheRotor) {
  const MotorParameters truth = irs();
  auto cc = config_for(truth);
  cc.standstill = true;
  cc.injection_frequencies = {1.0, 3.0, 10.0, 50.0};
  auto o = run_on_plant(truth, cc);
  ASSERT_EQ(o.run.stage(), CommissioningStage::Done) << o.run.abort_reason();
  EXPECT_LT(o.max_standstill_speed, 0.05);
  EXPECT_TRUE(o.run.record().no_load.empty());
  MotorParameters base;
  base.J = 0.004;
  base.Cf = 0.001;
  const auto r = evaluate_commissioning(o.run.record(), Nameplate::of(truth), base);
  EXPECT_FALSE(r.mechanics_identified);
  EXPECT_EQ(r.motor.J, 0.004);
  EXPECT_EQ(r.motor.Cf, 0.001);
  expect_within(r.motor.Rs, truth.Rs, 0.03, "Rs");
  expect_within(r.motor.Rr, truth.Rr, 0.03, "Rr");
  expect_within(r.motor.Ls, truth.Ls, 0.03, "Ls");
  expect_within(r.motor.M, truth.M, 0.03, "M");
  EXPECT_FALSE(r.notes.empty());
}

TEST(Commissioning, MeasuredImpedancesMatchTheCircuitTheyCameFrom) {
  // Ideal sensors: the DFT phasors must reproduce the T-circuit impedance of
  // the emulated motor almost exactly (checks the half-sample voltage alignment).
  const MotorParameters m;
  auto cc = config_for(m);
  cc.standstill = true;
  auto o = run_on_plant(m, cc, 1e-4, SensorConfig{});
  ASSERT_EQ(o.run.stage(), CommissioningStage::Done) << o.run.abort_reason();
  for (const auto& p : o.run.record().standstill) {
    const double w = 2.0 * kPi * p.frequency;
    const std::complex<double> z = std::complex<double>(m.Rs, w * m.Ls) + (w * m.M) * (w * m.M) / std::complex<double>(m.Rr, w * m.Lr);
    EXPECT_LT(std::abs(p.impedance - z) / std::abs(z), 2e-3) << p.frequency << " Hz: " << p.impedance << " vs " << z;
  }
  EXPECT_NEAR(o.run.record().dc_voltage / o.run.record().dc_current, m.Rs, 1e-3 * m.Rs);
}

TEST(Commissioning, OverCurrentAbortsWithTheInverterDisabled) {
  CommissioningRun run(config_for(MotorParameters{}), 1e-4);
  CommissioningInput in;
  in.v_dc = 560.0;
  auto out = run.step(in);
  EXPECT_TRUE(out.inverter.enable);
  in.t = 1e-4;
  in.inverter_enabled = true;
  in.i_abc = Abc(4.5, -2.25, -2.25);  // above 2 x the rated peak 2.02 A
  out = run.step(in);
  EXPECT_FALSE(out.inverter.enable);
  EXPECT_EQ(run.stage(), CommissioningStage::Aborted);
  EXPECT_NE(run.abort_reason().find("max_current"), std::string::npos) << run.abort_reason();
  in.i_abc.setZero();
  in.t = 2e-4;
  EXPECT_FALSE(run.step(in).inverter.enable);  // stays off
}

TEST(Commissioning, MeasuredOverVoltageAborts) {
  CommissioningRun run(config_for(MotorParameters{}), 1e-4);
  CommissioningInput in;
  in.v_dc = 560.0;
  run.step(in);
  in.t = 1e-4;
  in.v_abc = Abc(500.0, -250.0, -250.0);  // the limit is 1.05 x 325 V, and the run asked for a few volts
  EXPECT_FALSE(run.step(in).inverter.enable);
  EXPECT_NE(run.abort_reason().find("max_voltage"), std::string::npos) << run.abort_reason();
}

TEST(Commissioning, RotorTurningDuringStandstillTestsAborts) {
  CommissioningRun run(config_for(MotorParameters{}), 1e-4);
  CommissioningInput in;
  in.v_dc = 560.0;
  run.step(in);
  in.t = 1e-4;
  in.speed = 3.0;
  EXPECT_FALSE(run.step(in).inverter.enable);
  EXPECT_NE(run.abort_reason().find("brake"), std::string::npos) << run.abort_reason();
}

TEST(Commissioning, PlantTripAndLatchedFaultsAbort) {
  CommissioningRun run(config_for(MotorParameters{}), 1e-4);
  CommissioningInput in;
  in.v_dc = 560.0;
  in.faults = 1;
  EXPECT_FALSE(run.step(in).inverter.enable);
  EXPECT_NE(run.abort_reason().find("latched faults"), std::string::npos);

  CommissioningRun run2(config_for(MotorParameters{}), 1e-4);
  in.faults = 0;
  for (int k = 0; k < 5; ++k) {
    in.t = k * 1e-4;
    in.inverter_enabled = k > 0 && k < 4;  // the plant drops the inverter at step 4
    run2.step(in);
  }
  EXPECT_EQ(run2.stage(), CommissioningStage::Aborted);
  EXPECT_NE(run2.abort_reason().find("disabled the inverter"), std::string::npos) << run2.abort_reason();
}

TEST(Commissioning, SpeedLimitOnThePlantAbortsAndTheMotorCoasts) {
  const MotorParameters m;
  auto cc = config_for(m);
  cc.limits.max_speed = 100.0;  // below the 157 rad/s synchronous speed: the run-up must trip it
  auto o = run_on_plant(m, cc, 1e-4, SensorConfig{});
  ASSERT_EQ(o.run.stage(), CommissioningStage::Aborted);
  EXPECT_NE(o.run.abort_reason().find("acceleration"), std::string::npos) << o.run.abort_reason();
  EXPECT_NE(o.run.abort_reason().find("max_speed"), std::string::npos) << o.run.abort_reason();
  EXPECT_FALSE(o.plant_enabled_at_end);
}

TEST(Commissioning, ConfigProblemsNameTheField) {
  CommissioningConfig c = config_for(MotorParameters{});
  c.dc_time = 0.0;
  c.injection_frequencies = {};
  c.no_load_voltages = {1.5};
  const auto p = validate(c);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NE(p[0].find("dc_time"), std::string::npos);
  EXPECT_NE(p[1].find("injection_frequencies"), std::string::npos);
  EXPECT_NE(p[2].find("no_load_voltages"), std::string::npos);
  EXPECT_THROW(CommissioningRun(c, 1e-4), std::invalid_argument);
  CommissioningConfig d = config_for(MotorParameters{});
  d.limits.max_current = 1.0;  // below the default test current (rated peak 2.02 A)
  EXPECT_THROW(CommissioningRun(d, 1e-4), std::invalid_argument);
}

TEST(Commissioning, EvaluationRefusesAnIncompleteRecord) {
  CommissioningRecord r;
  try {
    evaluate_commissioning(r, Nameplate::of(MotorParameters{}), MotorParameters{});
    FAIL() << "expected IdentificationError";
  } catch (const IdentificationError& e) {
    EXPECT_EQ(e.field, "dc_test");
  }
  r.dc_voltage = 25.0;
  r.dc_current = 2.0;
  try {
    evaluate_commissioning(r, Nameplate::of(MotorParameters{}), MotorParameters{});
    FAIL() << "expected IdentificationError";
  } catch (const IdentificationError& e) {
    EXPECT_EQ(e.field, "standstill");
  }
}
