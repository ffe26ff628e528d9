// Low-speed sensorless DTC: the fast path's flux DC rejection and
// two-stage filter (flux_estimator.hpp), the blend's steadiness gate
// (speed_estimator.hpp) and the DTC's low-speed gain schedule and notch
// threshold (drive_controller.hpp). Measured effects on the whole loop are in
// docs/estimators.md, "Low-speed sensorless DTC"; these tests pin each part.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/dtc.hpp"
#include "drivebench/core/flux_estimator.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

namespace {

/// Open-loop V/f on the averaged inverter (Table A.1 motor, 1 N m brake):
/// `frequency(t)` Hz, rated flux plus a 10 V boost, soft start over 0.5 s.
/// Calls `observe(t, measurement, true speed)` every sample before the step.
void vf_run(const PlantConfig& pc, double t_end, const std::function<double(double)>& frequency,
            const std::function<void(double, const PlantMeasurement&, double)>& observe) {
  Plant plant(pc);
  const double dt = 1e-4;
  double theta = 0.0;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const PlantMeasurement m = plant.measure();
    observe(t, m, plant.truth().omega_m);
    const double ramp = std::min(1.0, t / 0.5);
    const double w = kTwoPi * frequency(t);
    const double v = ramp * (pc.motor.rated_flux() * w + 10.0);
    theta += ramp * w * dt;
    PlantInput pin;
    pin.inverter.enable = true;
    pin.inverter.kind = InverterCommand::Kind::Duty;
    for (int ph = 0; ph < 3; ++ph) pin.inverter.duty[ph] = 0.5 + v / 560.0 * std::cos(theta - ph * kTwoPi / 3.0);
    pin.load_torque = 1.0;
    plant.step(pin, dt);
  }
}

PlantConfig offset_plant(double offset) {
  PlantConfig pc;
  // Signs alternate so that Clarke keeps them (0.0133 A alpha-beta for 0.01 A).
  pc.sensors.current[0].offset = offset;
  pc.sensors.current[1].offset = -offset;
  pc.sensors.current[2].offset = offset;
  return pc;
}

struct Spread {
  double pp = 0.0;    ///< peak-to-peak of (estimate - truth), rad/s
  double rms = 0.0;   ///< rms of (estimate - truth) about its mean, rad/s
  double mean = 0.0;  ///< mean of (estimate - truth), rad/s
};

/// (estimate - truth) of a RotorFluxSpeed over [t0, t_end) of a V/f run.
Spread fast_path_error(const PlantConfig& pc, const RotorFluxSpeedConfig& fc, double hz, double t0, double t_end) {
  RotorFluxSpeed fast(pc.motor, fc);
  double lo = 1e9, hi = -1e9, sum = 0.0, sum2 = 0.0;
  int count = 0;
  vf_run(pc, t_end, [hz](double) { return hz; }, [&](double t, const PlantMeasurement& m, double truth) {
    const double e = fast.step(clarke(m.v_abc), clarke(m.i_abc), 1e-4) - truth;
    if (t < t0) return;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    sum += e;
    sum2 += e * e;
    ++count;
  });
  Spread s;
  s.pp = hi - lo;
  s.mean = sum / count;
  s.rms = std::sqrt(std::max(0.0, sum2 / count - s.mean * s.mean));
  return s;
}

}  // namespace

TEST(RotorFluxSpeed, FluxDcRejectionRemovesTheStatorFrequencyWobbleOfACurrentOffset) {
  // 10 Hz (about 270 rpm at 1 N m), 0.01 A offsets: the high-passed integrator
  // turns Rs i0 into a flux offset Rs i0 / wc (wc = 0.1 |w|), a constant vector
  // on the rotating flux, so the estimate wobbles once per electrical turn.
  const PlantConfig pc = offset_plant(0.01);
  RotorFluxSpeedConfig plain;
  RotorFluxSpeedConfig rejecting = plain;
  rejecting.flux_dc_rejection = kTwoPi * 2.0;
  const Spread off = fast_path_error(pc, plain, 10.0, 3.0, 4.0);
  const Spread on = fast_path_error(pc, rejecting, 10.0, 3.0, 4.0);
  std::printf("offset 0.01 A, 10 Hz: pp %.3f -> %.3f rad/s, rms %.3f -> %.3f, mean %.3f -> %.3f\n", off.pp, on.pp, off.rms,
              on.rms, off.mean, on.mean);
  EXPECT_LT(on.rms, 0.35 * off.rms);
  // Without an offset the rejection changes next to nothing.
  const Spread clean_off = fast_path_error(PlantConfig{}, plain, 10.0, 3.0, 4.0);
  const Spread clean_on = fast_path_error(PlantConfig{}, rejecting, 10.0, 3.0, 4.0);
  std::printf("no offset: rms %.3f -> %.3f, mean %.3f -> %.3f\n", clean_off.rms, clean_on.rms, clean_off.mean, clean_on.mean);
  EXPECT_LT(clean_on.rms, 1.2 * clean_off.rms + 0.01);
  EXPECT_LT(std::abs(clean_on.mean), 0.005 * kTwoPi * 10.0 / 2.0);
}

TEST(RotorFluxSpeed, APrefilterStageCutsTheCurrentNoise) {
  // 0.02 A rms current noise enters psi_r as sigma Ls Lr / M x noise, and the
  // per-sample angle increment divides it by dt.
  PlantConfig pc;
  for (auto& c : pc.sensors.current) c.noise_rms = 0.02;
  RotorFluxSpeedConfig one;
  one.tau = 0.002;
  RotorFluxSpeedConfig two = one;
  two.prefilter_tau = 0.001;
  const Spread a = fast_path_error(pc, one, 20.0, 2.0, 3.0);
  const Spread b = fast_path_error(pc, two, 20.0, 2.0, 3.0);
  std::printf("noise rms %.3f -> %.3f rad/s\n", a.rms, b.rms);
  EXPECT_LT(b.rms, 0.7 * a.rms);
}

TEST(RotorFluxSpeed, RefusesBadConfig) {
  const MotorParameters motor;
  RotorFluxSpeedConfig c;
  c.prefilter_tau = -1.0;
  EXPECT_THROW(RotorFluxSpeed(motor, c), std::invalid_argument);
  c = {};
  c.flux_dc_rejection = std::nan("");
  EXPECT_THROW(RotorFluxSpeed(motor, c), std::invalid_argument);
  c = {};
  c.omega_c = 0.0;
  EXPECT_THROW(RotorFluxSpeed(motor, c), std::invalid_argument);
  EstimatorConfig e;
  e.kind = EstimatorConfig::Kind::MesogiFll;
  e.speed_blend_gate = -0.1;
  EXPECT_THROW(make_speed_estimator(e, motor), std::invalid_argument);
}

namespace {
/// Worst |estimate - truth| (rad/s) of the MESOGI-FLL estimator with the fast
/// path over [t0, t1), on a V/f run whose frequency steps 10 -> 7.5 Hz at 3 s.
double blend_error_after_a_step(double gate, double t0, double t1) {
  const PlantConfig pc = offset_plant(0.0);
  EstimatorConfig ec = EstimatorConfig::table_4_2();
  ec.speed_blend_tau = 0.5;
  ec.fast_speed_tau = 0.002;
  ec.speed_blend_gate = gate;
  auto est = make_speed_estimator(ec, pc.motor);
  double worst = 0.0;
  vf_run(pc, t1, [](double t) { return t < 3.0 ? 10.0 : 7.5; }, [&](double t, const PlantMeasurement& m, double truth) {
    const EstimatorInput in = estimator_input(m);
    const double e = est->step(in, 1e-4).omega_m - truth;
    if (t >= t0) worst = std::max(worst, std::abs(e));
  });
  return worst;
}
}  // namespace

TEST(MesogiFllBlend, SteadinessGateKeepsTheFllTransientOutOfTheBias) {
  // After the step the fast path follows the rotor within ms while the
  // MESOGI-FLL estimate takes about a second at these frequencies; an
  // ungated bias learns that lag and carries it into the output.
  const double ungated = blend_error_after_a_step(0.0, 3.3, 4.5);
  const double gated = blend_error_after_a_step(0.005, 3.3, 4.5);
  std::printf("worst error 0.3-1.5 s after the step: ungated %.3f, gated %.3f rad/s\n", ungated, gated);
  EXPECT_LT(gated, 0.5 * ungated);
  // Before the step (steady state) both agree with the rotor.
  EXPECT_LT(blend_error_after_a_step(0.005, 2.0, 3.0), 0.02 * kTwoPi * 10.0 / 2.0);
}

namespace {
ControllerConfig dtc_config() {
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.max_current = 6.0;
  cc.dtc.speed_kp = 0.2;
  cc.dtc.speed_ki = 6.0;
  cc.dtc.magnetisation_time = 0.0;
  return cc;
}
/// Torque reference of the first active step for a 1 rad/s speed error.
double first_torque_reference(const ControllerConfig& cc, double reference_rpm) {
  auto ctrl = make_drive_controller(cc, MotorParameters{});
  ControllerInput in;
  in.run = true;
  in.v_dc = 560.0;
  in.speed_reference = rpm_to_rad_s(reference_rpm);
  in.speed_feedback = in.speed_reference - 1.0;
  return ctrl->step(in, 1e-4).torque_reference;
}
}  // namespace

TEST(DtcGainSchedule, ScalesKpBelowTheScheduleSpeedDownToTheMinimumScale) {
  ControllerConfig cc = dtc_config();
  const double plain = first_torque_reference(cc, 200.0);
  EXPECT_NEAR(plain, 0.2, 1e-9);  // kp x 1 rad/s, empty integral
  cc.dtc.gain_schedule_speed = rpm_to_rad_s(500.0);
  cc.dtc.gain_schedule_min_scale = 0.5;
  EXPECT_NEAR(first_torque_reference(cc, 400.0), 0.2 * 0.8, 1e-9);
  EXPECT_NEAR(first_torque_reference(cc, 200.0), 0.2 * 0.5, 1e-9);   // floor
  EXPECT_NEAR(first_torque_reference(cc, -400.0), 0.2 * 0.8, 1e-9);  // either direction
  EXPECT_NEAR(first_torque_reference(cc, 800.0), 0.2, 1e-9);
  // The operator's gains stay what parameters() reports, and a new kp is scaled too.
  auto ctrl = make_drive_controller(cc, MotorParameters{});
  ASSERT_TRUE(ctrl->set_parameter("speed_kp", 0.3).accepted);
  const auto params = ctrl->parameters();
  const auto kp = std::find_if(params.begin(), params.end(), [](const auto& p) { return p.first == "speed_kp"; });
  ASSERT_NE(kp, params.end());
  EXPECT_EQ(kp->second, 0.3);
  ControllerInput in;
  in.run = true;
  in.v_dc = 560.0;
  in.speed_reference = rpm_to_rad_s(250.0);
  in.speed_feedback = in.speed_reference - 1.0;
  EXPECT_NEAR(ctrl->step(in, 1e-4).torque_reference, 0.3 * 0.5, 1e-9);
}

TEST(DtcGainSchedule, RefusesAMinimumScaleOutsideZeroToOne) {
  ControllerConfig cc = dtc_config();
  cc.dtc.gain_schedule_min_scale = 0.0;
  EXPECT_THROW(make_drive_controller(cc, MotorParameters{}), std::invalid_argument);
  cc.dtc.gain_schedule_min_scale = 1.5;
  EXPECT_THROW(make_drive_controller(cc, MotorParameters{}), std::invalid_argument);
  cc.dtc.gain_schedule_min_scale = 1.0;
  EXPECT_NO_THROW(make_drive_controller(cc, MotorParameters{}));
}

TEST(StatorFluxObserver, DtcRefusesAnOffsetRatioOutsideZeroToAHalf) {
  ControllerConfig cc = dtc_config();
  for (const double bad : {0.0, 0.6, std::nan("")}) {
    cc.dtc.offset_ratio = bad;
    EXPECT_THROW(make_drive_controller(cc, MotorParameters{}), std::invalid_argument) << bad;
  }
  cc.dtc.offset_ratio = 0.5;
  EXPECT_NO_THROW(make_drive_controller(cc, MotorParameters{}));
}

TEST(DtcFeedbackNotch, ActsOnlyAboveItsMinimumFrequency) {
  // The same DTC with and without the notch, fed a feedback that ripples at
  // 10 Hz while its flux turns at 8-10 Hz: with a threshold above every
  // stator frequency of the run the notched controller must command exactly
  // what the plain one does; with the default 5 Hz it must not.
  auto torque_trace = [](double notch_k, double min_hz) {
    ControllerConfig cc = dtc_config();
    cc.dtc.feedback_notch_k = notch_k;
    cc.dtc.feedback_notch_min_frequency = kTwoPi * min_hz;
    PlantConfig pc;
    pc.inverter.model = InverterConfig::Model::Switching;
    Plant plant(pc);
    auto ctrl = make_drive_controller(cc, pc.motor);
    std::vector<double> te;
    const double dt = 1e-4;
    for (int k = 0; k < 20000; ++k) {
      const PlantMeasurement m = plant.measure();
      ControllerInput in;
      in.run = true;
      in.i_abc = m.i_abc;
      in.v_abc = m.v_abc;
      in.v_dc = m.v_dc;
      in.speed_reference = rpm_to_rad_s(250.0);
      in.speed_feedback = plant.truth().omega_m + 2.0 * std::sin(kTwoPi * 10.0 * k * dt);
      const ControllerOutput out = ctrl->step(in, dt);
      te.push_back(out.torque_reference);
      PlantInput pin;
      pin.inverter = out.command;
      pin.load_torque = 1.0;
      plant.step(pin, dt);
    }
    return te;
  };
  const auto plain = torque_trace(0.0, 5.0);
  EXPECT_EQ(torque_trace(0.5, 1000.0), plain);
  EXPECT_NE(torque_trace(0.5, 5.0), plain);
}

TEST(StatorFluxObserver, DriftLoopOnTheSmoothedRotationHoldsLowSpeedDtc) {
  // DTC with the encoder and ideal sensors at 174 rpm (dtc-nedc-encoder's
  // 15 km/h holds) and 1.46 N m. The drift loop had been gated and scaled on
  // the jerky flux rotation of DTC (active vectors ~390 rad/s, zero vectors
  // 0): the estimate rippled at the stator frequency and the speed swung
  // +-15 %. A pure integrator (exact here, no sensor offsets) holds within
  // about 1 %; the drift-free observer must hold within 1.5 % once settled.
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  pc.protection.max_current = 12.0;
  Plant plant(pc);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.max_current = 6.0;
  auto ctrl = make_drive_controller(cc, pc.motor);
  const double dt = 1e-4, ref = rpm_to_rad_s(174.0);
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 50000; ++k) {
    const PlantMeasurement m = plant.measure();
    PlantInput pin;
    pin.inverter = ctrl->step(controller_input(m, ref, m.encoder_speed), dt).command;
    pin.load_torque = 1.46;
    plant.step(pin, dt);
    if (k * dt >= 3.0) {
      lo = std::min(lo, plant.truth().omega_m);
      hi = std::max(hi, plant.truth().omega_m);
    }
  }
  std::printf("174 rpm: %.1f .. %.1f rpm\n", rad_s_to_rpm(lo), rad_s_to_rpm(hi));
  EXPECT_GT(lo, 0.985 * ref);
  EXPECT_LT(hi, 1.015 * ref);
}

TEST(StatorFluxObserver, NotchedMeanRemovesAFluxOffsetFasterWithoutBendingTheCircle) {
  // A 0.9 Wb stator flux turning at 7 Hz (200 rpm on the thesis motor), no
  // current, so v = d psi / dt. The observer starts at zero, i.e. with a DC
  // error of -psi(0) that the drift loop must remove. Its mean is a low-pass
  // of the rotating flux: at a = 0.2 |w| the loop also pulls on the rotating
  // part and the estimated circle comes out bent (amplitude and phase off by
  // about 3 a^2 / w^2). With the notch the mean carries no rotation, the
  // circle is exact and the faster loop removes the offset sooner than the
  // shipped a = min(5, 0.1 |w|).
  const double dt = 1e-4, w = kTwoPi * 7.0, psi0 = 0.9;
  struct Result {
    double settle = 0.0, steady = 0.0;
  };
  auto run = [&](const StatorFluxObserverConfig& c) {
    StatorFluxObserver obs(12.5, c);
    Result r;
    for (int k = 1; k <= 60000; ++k) {
      const double t = k * dt, tm = t - 0.5 * dt;  // the period-mean voltage
      const AlphaBeta v = w * psi0 * AlphaBeta(-std::sin(w * tm), std::cos(w * tm)) * (std::sin(0.5 * w * dt) / (0.5 * w * dt));
      const AlphaBeta psi = obs.step(v, AlphaBeta::Zero(), dt);
      const double err = (psi - psi0 * AlphaBeta(std::cos(w * t), std::sin(w * t))).norm() / psi0;
      if (err > 0.05) r.settle = t;
      if (t >= 5.0) r.steady = std::max(r.steady, err);
    }
    return r;
  };
  const Result shipped = run({5.0, 0.1, false});
  const Result fast_plain = run({10.0, 0.2, false});
  const Result fast_notch = run({10.0, 0.2, true});
  std::printf("shipped: settle %.2f s, steady %.2f %%; a = 0.2|w| plain: %.2f s, %.2f %%; with notch: %.2f s, %.3f %%\n", shipped.settle,
              100 * shipped.steady, fast_plain.settle, 100 * fast_plain.steady, fast_notch.settle, 100 * fast_notch.steady);
  EXPECT_LT(fast_notch.steady, 0.005);
  EXPECT_GT(fast_plain.steady, 3.0 * shipped.steady);
  EXPECT_LT(fast_notch.settle, 0.7 * shipped.settle);
}
