#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/dtc.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {
double deg(double d) { return d * kPi / 180.0; }
AlphaBeta at(double angle_deg) { return {std::cos(deg(angle_deg)), std::sin(deg(angle_deg))}; }
}  // namespace

TEST(DtcSwitchingTable, SectorsAreCentredOnTheActiveVectors) {
  EXPECT_EQ(DtcSwitchingTable::sector(at(0.0)), 1);
  EXPECT_EQ(DtcSwitchingTable::sector(at(-29.9)), 1);
  EXPECT_EQ(DtcSwitchingTable::sector(at(29.9)), 1);
  EXPECT_EQ(DtcSwitchingTable::sector(at(30.1)), 2);
  EXPECT_EQ(DtcSwitchingTable::sector(at(-30.1)), 6);
  EXPECT_EQ(DtcSwitchingTable::sector(at(180.0)), 4);
  EXPECT_EQ(DtcSwitchingTable::sector(at(-180.0)), 4);
  for (int k = 1; k <= 6; ++k) {
    // The active vector Vk lies at the centre of sector k.
    const AlphaBeta v = DtcSwitchingTable::voltage(k, 600.0);
    EXPECT_EQ(DtcSwitchingTable::sector(v), k);
    EXPECT_NEAR(v.norm(), 400.0, 1e-9);  // 2/3 Vdc, amplitude-invariant
    EXPECT_NEAR(std::atan2(v[1], v[0]), wrap_angle(deg(60.0 * (k - 1))), 1e-12);
  }
  EXPECT_NEAR(DtcSwitchingTable::voltage(0, 600.0).norm(), 0.0, 1e-12);
  EXPECT_NEAR(DtcSwitchingTable::voltage(7, 600.0).norm(), 0.0, 1e-12);
}

TEST(DtcSwitchingTable, Table41Entries) {
  for (int s = 1; s <= 6; ++s) {
    auto wrap = [](int v) { return (v - 1 + 12) % 6 + 1; };
    EXPECT_EQ(DtcSwitchingTable::table_entry(1, 1, s), wrap(s + 1));
    EXPECT_EQ(DtcSwitchingTable::table_entry(1, 0, s), 0);
    EXPECT_EQ(DtcSwitchingTable::table_entry(1, -1, s), wrap(s - 1));
    EXPECT_EQ(DtcSwitchingTable::table_entry(0, 1, s), wrap(s + 2));
    EXPECT_EQ(DtcSwitchingTable::table_entry(0, 0, s), 0);
    EXPECT_EQ(DtcSwitchingTable::table_entry(0, -1, s), wrap(s - 2));
  }
  // Spot checks written out: sector 1, S_phi=1: T+ V2, T- V6; S_phi=0: T+ V3, T- V5.
  EXPECT_EQ(DtcSwitchingTable::table_entry(1, 1, 1), 2);
  EXPECT_EQ(DtcSwitchingTable::table_entry(1, -1, 1), 6);
  EXPECT_EQ(DtcSwitchingTable::table_entry(0, 1, 1), 3);
  EXPECT_EQ(DtcSwitchingTable::table_entry(0, -1, 1), 5);
  EXPECT_EQ(DtcSwitchingTable::table_entry(0, -1, 6), 4);
}

TEST(DtcSwitchingTable, ZeroVectorNeedsOneLegSwitch) {
  DtcSwitchingTable table;
  for (int v = 1; v <= 6; ++v) {
    table.apply(v);
    const int z = table.select(1, 0, 1);
    EXPECT_TRUE(z == 0 || z == 7);
    const auto a = DtcSwitchingTable::states(v), b = DtcSwitchingTable::states(z);
    int changes = 0;
    for (int k = 0; k < 3; ++k) changes += a[k] != b[k];
    EXPECT_EQ(changes, 1) << "from V" << v;
    // Staying at zero torque keeps the same zero vector (no switching).
    EXPECT_EQ(table.select(0, 0, 3), z);
  }
}

TEST(DtcHysteresis, FluxComparatorHoldsInsideTheBand) {
  FluxHysteresis h(0.02);
  EXPECT_EQ(h.step(0.0), 1);      // initial state: increase
  EXPECT_EQ(h.step(-0.02), 0);    // <= -h -> decrease
  EXPECT_EQ(h.step(0.019), 0);    // inside: hold
  EXPECT_EQ(h.step(0.0201), 1);   // > h -> increase
  EXPECT_EQ(h.step(-0.0199), 1);  // inside: hold
}

TEST(DtcHysteresis, TorqueComparatorThreeLevels) {
  TorqueHysteresis h(0.3);
  EXPECT_EQ(h.step(0.1), 0);
  EXPECT_EQ(h.step(0.31), 1);
  EXPECT_EQ(h.step(0.1), 1);    // held until the torque reaches the reference
  EXPECT_EQ(h.step(-0.01), 0);  // crossed zero
  EXPECT_EQ(h.step(-0.2), 0);
  EXPECT_EQ(h.step(-0.31), -1);
  EXPECT_EQ(h.step(-0.1), -1);
  EXPECT_EQ(h.step(0.01), 0);
  EXPECT_EQ(h.step(1.0), 1);
  EXPECT_EQ(h.step(-1.0), -1);
}

TEST(StatorFluxObserver, IntegratesAndRemovesAnOffset) {
  // Supply with i = 0 whose period-mean voltage integrates exactly to
  // psi = e^{jwt} - 1 (started from zero flux, so the true circle is centred
  // on (-1, 0)); a (2, -1) V sensor offset drifts a pure integrator by
  // ~2.2 Wb/s. The drift-free form must also recentre the circle on 0.
  const double w = kTwoPi * 25.0, dt = 1e-4;
  const AlphaBeta offset{2.0, -1.0};
  StatorFluxObserver pure(12.5, 0.0), pure_offset(12.5, 0.0), robust(12.5, 5.0);
  double max_err_pure = 0.0, max_err_robust = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const AlphaBeta v = AlphaBeta{std::cos(w * (k + 1) * dt) - std::cos(w * k * dt),
                                  std::sin(w * (k + 1) * dt) - std::sin(w * k * dt)} / dt;
    pure.step(v, AlphaBeta::Zero(), dt);
    pure_offset.step(v + offset, AlphaBeta::Zero(), dt);
    robust.step(v + offset, AlphaBeta::Zero(), dt);
    const AlphaBeta circle{std::cos(w * (k + 1) * dt), std::sin(w * (k + 1) * dt)};
    max_err_pure = std::max(max_err_pure, (pure.psi() - (circle - AlphaBeta{1.0, 0.0})).norm());
    if (k > 25000) max_err_robust = std::max(max_err_robust, (robust.psi() - circle).norm());
  }
  EXPECT_LT(max_err_pure, 1e-9);                          // exact without offset
  EXPECT_GT((pure_offset.psi() - pure.psi()).norm(), 6.0);  // drifted ~2.2 Wb/s x 3 s
  EXPECT_LT(max_err_robust, 0.03);                        // drift and start-up offset removed
  EXPECT_NEAR(robust.voltage_offset()[0], offset[0], 0.1);
  EXPECT_NEAR(robust.voltage_offset()[1], offset[1], 0.1);
  EXPECT_NEAR(robust.omega_s(), w, 0.01 * w);
}

namespace {
struct DtcRun {
  double min_rpm = 1e9, max_rpm = -1e9;  // over the check window
  double max_flux_err = 0.0;              // | |psi_s true| - psi_ref | over the window, Wb
  double max_te_err = 0.0;                // |Te estimate - Te true| over the window, N m
  double max_psi_est_err = 0.0;           // |psi_s estimate - psi_s true| over the window, Wb
  double max_current = 0.0;               // peak |i_s| over the whole run, A
  int samples = 0;
  std::uint32_t faults = 0;
};

DtcRun run_dtc(double ref_rpm_1, double ref_rpm_2, double t_switch, double t_end, double t_check) {
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  Plant plant(pc);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  DtcController ctrl(cc, pc.motor);
  const double dt = 1e-4;
  DtcRun r;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const PlantMeasurement m = plant.measure();
    const ControllerInput in = controller_input(m, rpm_to_rad_s(k * dt < t_switch ? ref_rpm_1 : ref_rpm_2), m.encoder_speed);
    const ControllerOutput out = ctrl.step(in, dt);
    EXPECT_EQ(out.command.kind, InverterCommand::Kind::Switching);
    const PlantTruth before = plant.truth();
    if (before.t > t_check) {
      r.max_flux_err = std::max(r.max_flux_err, std::abs(before.psi_s.norm() - out.flux_reference));
      r.max_te_err = std::max(r.max_te_err, std::abs(ctrl.torque_estimate() - before.te));
      r.max_psi_est_err = std::max(r.max_psi_est_err, (ctrl.observer().psi() - before.psi_s).norm());
    }
    PlantInput pin;
    pin.inverter = out.command;
    pin.load_torque = 1.0;
    plant.step(pin, dt);
    const PlantTruth tr = plant.truth();
    r.max_current = std::max(r.max_current, tr.i_s.norm());
    if (tr.t > t_check) {
      r.min_rpm = std::min(r.min_rpm, rad_s_to_rpm(tr.omega_m));
      r.max_rpm = std::max(r.max_rpm, rad_s_to_rpm(tr.omega_m));
      ++r.samples;
    }
  }
  r.faults = plant.measure().faults;
  return r;
}
}  // namespace

TEST(DtcClosedLoop, SpeedStepOnSwitchingInverter) {
  // Magnetise, run up to 1200 rpm under a 1 N m brake, step down to 800 rpm
  // (the first two steps of Fig. 4.13, with encoder feedback).
  const DtcRun r = run_dtc(1200.0, 800.0, 1.0, 2.0, 1.5);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GE(r.samples, 4999);
  EXPECT_GT(r.min_rpm, 0.98 * 800.0);
  EXPECT_LT(r.max_rpm, 1.02 * 800.0);
  // The observer tracks the true flux, and the true flux stays within the
  // band plus one period of an active vector (2/3 Vdc dt) of its reference.
  EXPECT_LT(r.max_psi_est_err, 0.02);  // 2 % of the rated flux
  EXPECT_LT(r.max_flux_err, 0.02 + 2.0 / 3.0 * 560.0 * 1e-4 + 0.01);
  EXPECT_LT(r.max_te_err, 0.1);
  EXPECT_LT(r.max_current, 6.0);
}

TEST(DtcController, StopDisablesAndInvalidConfigThrows) {
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  auto c = make_drive_controller(cc, MotorParameters{});
  ControllerInput in;
  in.run = false;
  EXPECT_FALSE(c->step(in, 1e-4).command.enable);
  in.run = true;
  const auto out = c->step(in, 1e-4);
  EXPECT_TRUE(out.command.enable);
  EXPECT_EQ(out.command.kind, InverterCommand::Kind::Switching);
  EXPECT_EQ(out.command.switches, (SwitchStates{1, 0, 0}));  // magnetisation starts with V1
  cc.dtc.flux_band = 0.0;
  EXPECT_THROW(make_drive_controller(cc, MotorParameters{}), std::invalid_argument);
}

namespace {
// Encoder feedback plus a ripple at the stator frequency (amplitude `ripple`
// mech rad/s, phase-locked to the true stator flux), as a current-sensor
// offset puts on a sensorless estimate. Returns the speed swing (max - min,
// rpm) over the last 0.5 s at 1200 rpm, 1 N m.
double speed_swing_with_feedback_ripple(double notch_k, double ripple) {
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  Plant plant(pc);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.dtc.speed_kp = 0.2;
  cc.dtc.speed_ki = 6.0;
  cc.dtc.feedback_notch_k = notch_k;
  DtcController ctrl(cc, pc.motor);
  const double dt = 1e-4;
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 20000; ++k) {
    const PlantMeasurement m = plant.measure();
    const PlantTruth tr = plant.truth();
    const ControllerInput in = controller_input(m, rpm_to_rad_s(1200.0), m.encoder_speed + ripple * std::sin(std::atan2(tr.psi_s[1], tr.psi_s[0])));
    PlantInput pin;
    pin.inverter = ctrl.step(in, dt).command;
    pin.load_torque = 1.0;
    plant.step(pin, dt);
    if (k >= 15000) {
      lo = std::min(lo, rad_s_to_rpm(plant.truth().omega_m));
      hi = std::max(hi, rad_s_to_rpm(plant.truth().omega_m));
    }
  }
  return hi - lo;
}
}  // namespace

TEST(DtcController, FeedbackNotchRemovesAStatorFrequencyRippleOfTheSpeedFeedback) {
  // 5 rad/s (48 rpm) of ripple at ~41 Hz: without the notch the speed PI
  // turns it into torque and speed ripple; with it the speed stays close to
  // the clean-feedback swing.
  const double clean = speed_swing_with_feedback_ripple(0.0, 0.0);
  const double plain = speed_swing_with_feedback_ripple(0.0, 5.0);
  const double notched = speed_swing_with_feedback_ripple(0.5, 5.0);
  EXPECT_GT(plain, 2.0 * clean);
  EXPECT_LT(notched, 0.5 * plain);
  EXPECT_LT(notched, 0.01 * 1200.0);  // within the 1 % target band (peak to peak)
}

TEST(DtcController, NegativeFeedbackNotchIsRefused) {
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.dtc.feedback_notch_k = -0.1;
  EXPECT_THROW(DtcController(cc, MotorParameters{}), std::invalid_argument);
}

namespace {
// An NEDC-like stop and restart with the encoder (dtc-nedc-encoder's 15 km/h
// holds): 174 rpm under a 1.45 N m brake that opposes rotation (none at rest),
// down to a standstill for 4 s, back up to 174 rpm in 1 s and held.
struct RestartRun {
  double flux_at_rest = 0.0;      // true |psi_s| at the end of the standstill, Wb
  double restart_err_pct = 0.0;   // max |speed error| over the hold's first 1.5 s after its 1 s settle, % of ref
  double hold_err_pct = 0.0;      // the same over the hold before the stop
};

RestartRun run_restart(bool hold_flux) {
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  Plant plant(pc);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.max_current = 6.0;
  cc.dtc.hold_flux = hold_flux;
  DtcController ctrl(cc, pc.motor);
  const double dt = 1e-4, hold = 174.0;
  // t: 0-2 s up and hold, 2-2.5 s down, 2.5-6.5 s rest, 6.5-7.5 s up, hold to 10 s.
  auto ref = [&](double t) {
    if (t < 0.5) return hold * t / 0.5;
    if (t < 2.0) return hold;
    if (t < 2.5) return hold * (2.5 - t) / 0.5;
    if (t < 6.5) return 0.0;
    if (t < 7.5) return hold * (t - 6.5);
    return hold;
  };
  RestartRun r;
  const int n = static_cast<int>(std::lround(10.0 / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const PlantMeasurement m = plant.measure();
    const ControllerOutput out = ctrl.step(controller_input(m, rpm_to_rad_s(ref(t)), m.encoder_speed), dt);
    PlantInput pin;
    pin.inverter = out.command;
    pin.load_torque = 1.45 * std::clamp(plant.truth().omega_m / 1.0, -1.0, 1.0);
    plant.step(pin, dt);
    const PlantTruth tr = plant.truth();
    const double err = 100.0 * std::abs(rad_s_to_rpm(tr.omega_m) - hold) / hold;
    if (tr.t > 1.5 && tr.t < 2.0) r.hold_err_pct = std::max(r.hold_err_pct, err);
    if (tr.t > 8.5 && tr.t < 10.0) r.restart_err_pct = std::max(r.restart_err_pct, err);
    if (k == static_cast<int>(std::lround(6.5 / dt)) - 1) r.flux_at_rest = tr.psi_s.norm();
  }
  return r;
}
}  // namespace

TEST(DtcController, HoldFluxKeepsTheMotorMagnetisedAtAStandstill) {
  // Table 4.1 as printed: a zero vector whenever the torque is in its band, so
  // at rest with no torque demand the stator is shorted and the flux decays
  // to nothing; the restart then magnetises the motor while accelerating.
  const RestartRun plain = run_restart(false);
  const RestartRun held = run_restart(true);
  std::printf("hold_flux off: flux at rest %.3f Wb, hold %.2f %%, after restart %.2f %%\n", plain.flux_at_rest,
              plain.hold_err_pct, plain.restart_err_pct);
  std::printf("hold_flux on:  flux at rest %.3f Wb, hold %.2f %%, after restart %.2f %%\n", held.flux_at_rest,
              held.hold_err_pct, held.restart_err_pct);
  EXPECT_LT(plain.flux_at_rest, 0.2);
  EXPECT_GT(held.flux_at_rest, 0.9);
  EXPECT_LT(held.restart_err_pct, 0.8 * plain.restart_err_pct);  // measured 3.1 against 5.1 %
}
