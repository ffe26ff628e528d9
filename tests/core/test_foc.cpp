// Indirect field-oriented control on the emulated bench: the real Plant
// (averaged inverter, Vdc 560 V, powder brake unless stated), encoder speed
// feedback, 10 kHz control. The flux frame of the controller is checked
// against the plant's true rotor flux and currents.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/foc.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/pwm_modulator.hpp"

using namespace drivebench::core;

namespace {

constexpr double kDt = 1e-4;

struct StepView {
  double t;  ///< time at the end of the period just simulated, s
  const PlantTruth& before;  ///< truth at the sampling instant of the step (t - dt)
  const PlantTruth& after;   ///< truth at t
  const FocController& ctrl;
  const ControllerOutput& out;
};

struct FocBench {
  ControllerConfig cfg;
  PlantConfig plant;
  std::function<double(double)> ref_rpm = [](double) { return 1000.0; };
  std::function<double(double)> load_nm = [](double) { return 1.0; };
  FocBench() { cfg.kind = ControllerConfig::Kind::Foc; }

  std::uint32_t simulate(double t_end, const std::function<void(const StepView&)>& observe) const {
    Plant p(plant);
    FocController c(cfg, plant.motor);
    const int n = static_cast<int>(std::lround(t_end / kDt));
    PlantTruth before = p.truth();
    for (int k = 0; k < n; ++k) {
      const double t = k * kDt;
      const PlantMeasurement m = p.measure();
      const ControllerInput in = controller_input(m, rpm_to_rad_s(ref_rpm(t)), m.encoder_speed);
      const ControllerOutput out = c.step(in, kDt);
      PlantInput pin;
      pin.inverter = out.command;
      pin.load_torque = load_nm(t);
      p.step(pin, kDt);
      const PlantTruth after = p.truth();
      observe(StepView{t + kDt, before, after, c, out});
      before = after;
    }
    return p.measure().faults;
  }
};

struct SpeedWindow {
  double t0, t1;
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  int n = 0;
  void add(double t, double rpm) {
    if (t <= t0 || t > t1) return;
    lo = std::min(lo, rpm);
    hi = std::max(hi, rpm);
    ++n;
  }
};

double angle_error(double a, double b) { return std::abs(wrap_angle(a - b)); }

}  // namespace

TEST(FocClosedLoop, SpeedSteps1200To800At1NmTrackWithin1Percent) {
  FocBench r;
  r.ref_rpm = [](double t) { return t < 1.5 ? 1200.0 : 800.0; };
  SpeedWindow w1{1.0, 1.5}, w2{2.5, 3.0};
  double min_after_step = 1e9;
  const auto faults = r.simulate(3.0, [&](const StepView& s) {
    const double rpm = rad_s_to_rpm(s.after.omega_m);
    w1.add(s.t, rpm);
    w2.add(s.t, rpm);
    if (s.t > 1.5) min_after_step = std::min(min_after_step, rpm);
  });
  EXPECT_EQ(faults, 0u);
  ASSERT_GE(w1.n, 4999);
  ASSERT_GE(w2.n, 4999);
  EXPECT_GT(w1.lo, 0.99 * 1200.0);
  EXPECT_LT(w1.hi, 1.01 * 1200.0);
  EXPECT_GT(w2.lo, 0.99 * 800.0);
  EXPECT_LT(w2.hi, 1.01 * 800.0);
  EXPECT_GT(min_after_step, 0.95 * 800.0);  // the step does not undershoot wildly
}

TEST(FocClosedLoop, LoadStepAt1200RpmRecoversWithin300ms) {
  // Fig. 4.14-style brake step 0.5 -> 2 N m at 1200 rpm.
  FocBench r;
  r.ref_rpm = [](double) { return 1200.0; };
  r.load_nm = [](double t) { return t < 1.0 ? 0.5 : 2.0; };
  double dip = 1e9, last_outside = 0.0, te_end = 0.0;
  SpeedWindow before{0.8, 1.0}, after{1.3, 2.0};
  const auto faults = r.simulate(2.0, [&](const StepView& s) {
    const double rpm = rad_s_to_rpm(s.after.omega_m);
    before.add(s.t, rpm);
    after.add(s.t, rpm);
    if (s.t > 1.0) {
      dip = std::min(dip, rpm);
      if (std::abs(rpm - 1200.0) > 0.01 * 1200.0) last_outside = s.t;
    }
    te_end = s.after.te;
  });
  EXPECT_EQ(faults, 0u);
  EXPECT_GT(before.lo, 0.99 * 1200.0);
  EXPECT_LT(before.hi, 1.01 * 1200.0);
  EXPECT_LT(dip, 0.995 * 1200.0);  // the step is felt (the test is not vacuous)
  EXPECT_GT(dip, 0.95 * 1200.0);
  EXPECT_LT(last_outside - 1.0, 0.3) << "back within 1 % only at t = " << last_outside;
  EXPECT_GT(after.lo, 0.99 * 1200.0);
  EXPECT_LT(after.hi, 1.01 * 1200.0);
  // The motor now delivers the brake torque plus friction.
  EXPECT_NEAR(te_end, 2.0 + r.plant.motor.Cf * rpm_to_rad_s(1200.0), 0.1);
}

TEST(FocClosedLoop, ReversalThroughZeroSpeed) {
  FocBench r;
  r.ref_rpm = [](double t) { return t < 1.0 ? 1000.0 : -1000.0; };
  r.load_nm = [](double) { return 0.5; };
  SpeedWindow w1{0.7, 1.0}, w2{1.6, 2.2};
  double psi_min_after = 1e9;
  const auto faults = r.simulate(2.2, [&](const StepView& s) {
    const double rpm = rad_s_to_rpm(s.after.omega_m);
    w1.add(s.t, rpm);
    w2.add(s.t, rpm);
    if (s.t > 1.0) psi_min_after = std::min(psi_min_after, s.after.psi_r.norm());
  });
  EXPECT_EQ(faults, 0u);
  ASSERT_GE(w2.n, 5999);
  EXPECT_GT(w1.lo, 990.0);
  EXPECT_LT(w1.hi, 1010.0);
  EXPECT_GT(w2.lo, -1010.0);
  EXPECT_LT(w2.hi, -990.0);
  // The flux is kept through zero speed (no loss of orientation).
  EXPECT_GT(psi_min_after, 0.9 * r.plant.motor.M * rated_magnetising_current(r.plant.motor));
}

TEST(FocClosedLoop, PeakCurrentStaysWithinMaxCurrent) {
  // A tight current limit and a torque limit well above it: the current
  // limit is what binds during the reversal, and |i_s| (true, every period,
  // magnetisation included) must stay within max_current + 10 %.
  for (const double imax : {3.0, 5.0}) {
    FocBench r;
    r.cfg.max_current = imax;
    r.cfg.foc.max_torque = 50.0;
    r.ref_rpm = [](double t) { return t < 0.8 ? 1200.0 : -1200.0; };
    r.load_nm = [](double) { return 0.5; };
    double peak = 0.0, peak_ref = 0.0, min_id_ref = 1e9;
    const auto faults = r.simulate(1.2, [&](const StepView& s) {
      peak = std::max(peak, s.after.i_s.norm());
      peak_ref = std::max(peak_ref, s.ctrl.current_reference().norm());
      min_id_ref = std::min(min_id_ref, s.ctrl.current_reference()[0]);
    });
    EXPECT_EQ(faults, 0u);
    // The reference itself respects the limit, with i_d kept at its rated
    // value (priority): only i_q gives way.
    EXPECT_LE(peak_ref, imax * (1.0 + 1e-12));
    EXPECT_NEAR(min_id_ref, rated_magnetising_current(r.plant.motor), 1e-9);
    EXPECT_LE(peak, 1.1 * imax) << "max_current " << imax;
    EXPECT_GT(peak, 0.9 * imax) << "the limit is not reached, the test is vacuous";
  }
}

TEST(FocClosedLoop, CurrentLoopTracksDqReferencesInTheFluxFrame) {
  // dq currents from the plant's true stator current, in the controller's
  // flux frame at the sampling instant, against the reference set one period
  // earlier. Steady state at 1200 rpm, then the transient of a speed step.
  FocBench r;
  r.ref_rpm = [](double t) { return t < 1.0 ? 1200.0 : 1100.0; };
  Dq prev_ref = Dq::Zero();
  double max_ed = 0.0, sum_eq = 0.0, sum_iq = 0.0;
  int n_ss = 0;
  double iq_jump_ref = 0.0, iq_err_2ms = 1e9, iq_ref_at_step = 0.0;
  r.simulate(1.02, [&](const StepView& s) {
    const double t_sample = s.t - kDt;
    const Dq i = park(s.before.i_s, s.ctrl.flux_angle());
    if (t_sample > 0.7 && t_sample <= 1.0) {
      max_ed = std::max(max_ed, std::abs(i[0] - prev_ref[0]));
      sum_eq += i[1] - prev_ref[1];
      sum_iq += prev_ref[1];
      ++n_ss;
    }
    if (std::abs(t_sample - 1.0) < 0.5 * kDt) iq_ref_at_step = prev_ref[1];
    if (std::abs(t_sample - 1.0005) < 0.5 * kDt) iq_jump_ref = prev_ref[1] - iq_ref_at_step;
    if (std::abs(t_sample - 1.002) < 0.5 * kDt) iq_err_2ms = std::abs(i[1] - prev_ref[1]);
    prev_ref = s.ctrl.current_reference();
  });
  ASSERT_GT(n_ss, 2000);
  const double id_ref = rated_magnetising_current(r.plant.motor);
  EXPECT_LT(max_ed, 0.02 * id_ref);
  EXPECT_LT(std::abs(sum_eq / n_ss), 0.02 * std::abs(sum_iq / n_ss));  // mean q error < 2 % of i_q*
  EXPECT_GT(sum_iq / n_ss, 0.2);  // 1 N m needs ~0.4 A of i_q
  // The speed step asks for a large negative i_q* (braking at the limit).
  EXPECT_LT(iq_jump_ref, -1.0);
  EXPECT_LT(iq_err_2ms, 0.1 * std::abs(iq_jump_ref));
}

TEST(FocClosedLoop, RotorFluxMagnitudeAndOrientationMatchThePlant) {
  FocBench r;
  r.ref_rpm = [](double) { return 1200.0; };
  double worst_mag = 0.0, worst_angle = 0.0, worst_est = 0.0, worst_te = 0.0, flux_end_magnetisation = 0.0;
  double psi_ref = 0.0;
  r.simulate(1.5, [&](const StepView& s) {
    const double t_sample = s.t - kDt;
    // Magnetisation: the current model follows the true rotor-flux rise.
    if (t_sample < r.cfg.foc.magnetisation_time && t_sample > 0.02)
      worst_est = std::max(worst_est, std::abs(s.ctrl.rotor_flux_estimate() - s.after.psi_r.norm()) /
                                          s.after.psi_r.norm());
    if (std::abs(t_sample - r.cfg.foc.magnetisation_time) < 0.5 * kDt) flux_end_magnetisation = s.before.psi_r.norm();
    if (t_sample > 1.0) {
      psi_ref = s.out.flux_reference;
      worst_mag = std::max(worst_mag, std::abs(s.before.psi_r.norm() / psi_ref - 1.0));
      const double psi_angle = std::atan2(s.before.psi_r[1], s.before.psi_r[0]);
      worst_angle = std::max(worst_angle, angle_error(psi_angle, s.ctrl.flux_angle()));
      worst_te = std::max(worst_te, std::abs(s.after.te - s.out.torque_reference));
    }
  });
  EXPECT_NEAR(psi_ref, r.plant.motor.M * rated_magnetising_current(r.plant.motor), 1e-9);
  EXPECT_LT(worst_mag, 0.03);
  EXPECT_LT(worst_angle, 0.02);  // rad
  EXPECT_LT(worst_est, 0.01);
  EXPECT_GT(flux_end_magnetisation, 0.97 * psi_ref);
  // Torque from the true flux and current against the controller's torque
  // reference (the current loop's one-period lag allows a small difference).
  EXPECT_LT(worst_te, 0.1);
}

TEST(FocController, VoltageIsAppliedAtTheMidPeriodAngle) {
  // The duties of step k act over [t_k, t_k+1]: the applied alpha-beta
  // voltage, seen in the frame at theta_k + omega_s dt / 2, is the dq command.
  ControllerConfig cfg;
  cfg.kind = ControllerConfig::Kind::Foc;
  cfg.foc.magnetisation_time = 0.0;
  FocController c(cfg, MotorParameters{});
  ControllerInput in;
  in.speed_reference = 150.0;
  in.speed_feedback = 120.0;  // ~1150 rpm: omega_s dt / 2 ~ 0.013 rad
  double worst = 0.0, shift = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double ph = 0.025 * k;
    in.i_abc = 1.5 * Abc{std::cos(ph), std::cos(ph - 2.0944), std::cos(ph + 2.0944)};
    const ControllerOutput o = c.step(in, kDt);
    const AlphaBeta v = clarke(phase_voltages_from_duty(o.command.duty, in.v_dc));
    const double theta_mid = c.flux_angle() + 0.5 * o.omega_s * kDt;
    worst = std::max(worst, (park(v, theta_mid) - c.voltage_command()).norm());
    shift = std::max(shift, (park(v, c.flux_angle()) - c.voltage_command()).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(shift, 1.0);  // V: without the half-period advance it would differ
}

TEST(FocController, MagnetisesBeforeAnyTorque) {
  FocBench r;
  r.ref_rpm = [](double) { return 1000.0; };
  double max_speed_magnetising = 0.0, max_te_ref = 0.0;
  r.simulate(0.35, [&](const StepView& s) {
    if (s.t - kDt < r.cfg.foc.magnetisation_time - kDt) {
      max_speed_magnetising = std::max(max_speed_magnetising, std::abs(s.after.omega_m));
      max_te_ref = std::max(max_te_ref, std::abs(s.out.torque_reference));
      EXPECT_EQ(s.ctrl.current_reference()[1], 0.0);
    }
  });
  EXPECT_EQ(max_te_ref, 0.0);
  EXPECT_LT(max_speed_magnetising, 1e-3);
}

TEST(FocController, RunFalseDisablesAndResets) {
  ControllerConfig cfg;
  cfg.kind = ControllerConfig::Kind::Foc;
  const MotorParameters motor;
  FocController c(cfg, motor), fresh(cfg, motor);
  ControllerInput in;
  in.speed_reference = 100.0;
  in.speed_feedback = 50.0;
  in.i_abc = {1.0, -0.5, -0.5};
  for (int k = 0; k < 4000; ++k) c.step(in, kDt);
  EXPECT_NE(c.rotor_flux_estimate(), 0.0);
  EXPECT_NE(c.flux_angle(), 0.0);
  ControllerInput off = in;
  off.run = false;
  const ControllerOutput o = c.step(off, kDt);
  EXPECT_FALSE(o.command.enable);
  EXPECT_EQ(c.rotor_flux_estimate(), 0.0);
  EXPECT_EQ(c.flux_angle(), 0.0);
  // After the restart it behaves exactly like a new controller.
  for (int k = 0; k < 3500; ++k) {
    in.i_abc = {std::cos(0.01 * k), std::cos(0.01 * k - 2.0944), std::cos(0.01 * k + 2.0944)};
    const ControllerOutput a = c.step(in, kDt), b = fresh.step(in, kDt);
    ASSERT_EQ(a.command.duty, b.command.duty) << k;
    ASSERT_EQ(a.torque_reference, b.torque_reference) << k;
  }
}

TEST(FocController, ClosedLoopIsBitReproducible) {
  FocBench r;
  r.ref_rpm = [](double t) { return t < 0.5 ? 900.0 : -300.0; };
  std::vector<double> a, b;
  a.reserve(8000);
  b.reserve(8000);
  r.simulate(0.8, [&](const StepView& s) { a.push_back(s.out.command.duty[0] + 3.0 * s.out.command.duty[1]); });
  r.simulate(0.8, [&](const StepView& s) { b.push_back(s.out.command.duty[0] + 3.0 * s.out.command.duty[1]); });
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << k;  // exact, not near
}

TEST(FocController, FactoryBuildsItAndInvalidConfigThrows) {
  const MotorParameters motor;
  ControllerConfig good;
  good.kind = ControllerConfig::Kind::Foc;
  auto c = make_drive_controller(good, motor);
  ASSERT_NE(c, nullptr);
  EXPECT_NE(dynamic_cast<FocController*>(c.get()), nullptr);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::function<void(ControllerConfig&)>> bad{
      [](ControllerConfig& x) { x.foc.speed_kp = -0.1; },
      [&](ControllerConfig& x) { x.foc.speed_ki = nan; },
      [](ControllerConfig& x) { x.foc.current_bandwidth = 0.0; },
      [](ControllerConfig& x) { x.foc.flux_reference = -1.0; },
      [](ControllerConfig& x) { x.foc.max_torque = -1.0; },
      [](ControllerConfig& x) { x.foc.magnetisation_time = -0.1; },
      [](ControllerConfig& x) { x.foc.max_voltage = -5.0; },
      [](ControllerConfig& x) { x.foc.voltage_margin = 0.0; },
      [](ControllerConfig& x) { x.foc.voltage_margin = 1.5; },
      [](ControllerConfig& x) { x.max_current = 0.0; },
      [](ControllerConfig& x) { x.max_current = 1.2; },  // below the ~1.46 A magnetising current
      [](ControllerConfig& x) { x.foc.flux_reference = 2.0; },  // needs 3 A of i_d > 2.5 A limit
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    ControllerConfig cfg = good;
    cfg.max_current = 2.5;
    bad[k](cfg);
    EXPECT_THROW(make_drive_controller(cfg, motor), std::invalid_argument) << "case " << k;
  }
  ControllerConfig ok = good;
  ok.max_current = 2.5;
  EXPECT_NO_THROW(make_drive_controller(ok, motor));
  MotorParameters broken;
  broken.Rr = -1.0;
  EXPECT_THROW(make_drive_controller(good, broken), std::invalid_argument);
  FocController f(good, motor);
  ControllerInput in;
  EXPECT_THROW(f.step(in, 0.0), std::invalid_argument);
}

TEST(FocClosedLoop, DecouplingKeepsIdSteadyDuringTorqueTransients) {
  // Braking 1200 -> 800 rpm at the torque limit: the q current jumps by ~3 A
  // and omega_s sigma Ls i_q (~70 V) appears on the d axis. With the
  // feed-forward the d current barely moves; without it the PI must absorb it.
  auto worst_id_error = [](bool decoupling) {
    FocBench r;
    r.cfg.foc.decoupling = decoupling;
    r.ref_rpm = [](double t) { return t < 0.8 ? 1200.0 : 800.0; };
    const double id_ref = rated_magnetising_current(r.plant.motor);
    double worst = 0.0;
    r.simulate(0.9, [&](const StepView& s) {
      if (s.t > 0.8) worst = std::max(worst, std::abs(park(s.before.i_s, s.ctrl.flux_angle())[0] - id_ref));
    });
    return worst;
  };
  const double with = worst_id_error(true), without = worst_id_error(false);
  EXPECT_LT(with, 0.05 * 1.46);
  EXPECT_LT(2.0 * with, without) << "with " << with << " A, without " << without << " A";
}

TEST(FocClosedLoop, FieldWeakeningAboveBaseSpeedKeepsVoltageAndFlux) {
  // 1800 rpm needs ~400 V at rated flux, more than Vdc/sqrt(3) = 323 V: the
  // flux reference is lowered and the plant's rotor flux follows it.
  FocBench r;
  r.ref_rpm = [](double t) { return t < 0.8 ? 1200.0 : 1800.0; };
  r.load_nm = [](double) { return 0.5; };
  const double v_lim = r.plant.inverter.vdc / std::sqrt(3.0);
  const double psi_rated = r.plant.motor.M * rated_magnetising_current(r.plant.motor);
  SpeedWindow w{1.6, 2.0};
  double v_peak = 0.0, worst_flux = 0.0, psi_ref = 0.0;
  const auto faults = r.simulate(2.0, [&](const StepView& s) {
    w.add(s.t, rad_s_to_rpm(s.after.omega_m));
    v_peak = std::max(v_peak, s.out.voltage_amplitude);
    if (s.t > 1.6) {
      psi_ref = s.out.flux_reference;
      worst_flux = std::max(worst_flux, std::abs(s.before.psi_r.norm() / psi_ref - 1.0));
    }
  });
  EXPECT_EQ(faults, 0u);
  EXPECT_GT(w.lo, 0.99 * 1800.0);
  EXPECT_LT(w.hi, 1.01 * 1800.0);
  EXPECT_LE(v_peak, v_lim * (1.0 + 1e-12));
  EXPECT_LT(psi_ref, 0.85 * psi_rated);
  EXPECT_LT(worst_flux, 0.03);
}

TEST(FocClosedLoop, CarrierPwmInverterTracksSpeedAndFlux) {
  FocBench r;
  r.plant.inverter.model = InverterConfig::Model::CarrierPwm;
  r.ref_rpm = [](double) { return 1000.0; };
  SpeedWindow w{0.8, 1.2};
  double worst_flux = 0.0;
  const auto faults = r.simulate(1.2, [&](const StepView& s) {
    w.add(s.t, rad_s_to_rpm(s.after.omega_m));
    if (s.t > 0.8) worst_flux = std::max(worst_flux, std::abs(s.before.psi_r.norm() / s.out.flux_reference - 1.0));
  });
  EXPECT_EQ(faults, 0u);
  EXPECT_GT(w.lo, 990.0);
  EXPECT_LT(w.hi, 1010.0);
  EXPECT_LT(worst_flux, 0.03);
}

TEST(FocClosedLoop, MismatchedMotorParametersStillTrackSpeed) {
  // Controller tuned with Table A.1, plant with the IRS set of Table 2.4
  // (Rr 28 % lower, M 12 % lower): the slip relation is detuned, so the flux
  // is no longer at its reference, but the speed loop still holds 1 %.
  FocBench r;
  MotorParameters& m = r.plant.motor;
  m.Rs = 11.89;
  m.Rr = 7.66;
  m.M = 0.578;
  m.Ls = m.Lr = 0.629;
  r.ref_rpm = [](double t) { return t < 1.0 ? 1200.0 : 800.0; };
  Plant plant(r.plant);
  FocController c(r.cfg, MotorParameters{});  // nominal parameters
  SpeedWindow w1{0.7, 1.0}, w2{1.5, 1.8};
  double flux_dev = 0.0;
  for (int k = 0; k < 18000; ++k) {
    const double t = k * kDt;
    const PlantMeasurement meas = plant.measure();
    const ControllerInput in = controller_input(meas, rpm_to_rad_s(r.ref_rpm(t)), meas.encoder_speed);
    PlantInput pin;
    pin.inverter = c.step(in, kDt).command;
    pin.load_torque = 1.0;
    plant.step(pin, kDt);
    const double rpm = rad_s_to_rpm(plant.truth().omega_m);
    w1.add(t + kDt, rpm);
    w2.add(t + kDt, rpm);
    if (t > 1.5) flux_dev = std::max(flux_dev, std::abs(plant.truth().psi_r.norm() / c.rated_rotor_flux() - 1.0));
  }
  EXPECT_EQ(plant.measure().faults, 0u);
  EXPECT_GT(w1.lo, 0.99 * 1200.0);
  EXPECT_LT(w1.hi, 1.01 * 1200.0);
  EXPECT_GT(w2.lo, 0.99 * 800.0);
  EXPECT_LT(w2.hi, 1.01 * 800.0);
  EXPECT_GT(flux_dev, 0.05);  // detuning is visible (the plant really differs)
}
