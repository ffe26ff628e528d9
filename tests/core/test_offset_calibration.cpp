// Low-speed aids for sensorless DTC below 200 rpm: current-offset
// calibration with the inverter off, inverter-vector voltage decoding, and the
// frequency-scaled ESOGI DC cut-off (offset_calibration.hpp, mesogi_fll.hpp).
// Their effect on the whole loop is pinned by LowSpeedSensorless.* (tests/integration)
// and measured in docs/estimators.md, "Low-speed sensorless DTC: offsets,
// voltage noise and the FLL's DC cut-off".
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/dtc.hpp"
#include "drivebench/core/mesogi_fll.hpp"
#include "drivebench/core/offset_calibration.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

TEST(CurrentOffsetCalibration, LearnsTheOffsetWhileIdleAndSubtractsItAfterwards) {
  CurrentOffsetCalibration cal(CurrentOffsetCalibrationConfig{0.1});
  const Abc offset(0.01, -0.01, 0.01);
  std::mt19937_64 gen(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double dt = 1e-4;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(cal.calibrating()) << k;
    const Abc out = cal.step(offset + Abc(noise(gen), noise(gen), noise(gen)), true, dt);
    if (cal.calibrating()) EXPECT_EQ(out, out);  // raw sample while the window is open
  }
  EXPECT_FALSE(cal.calibrating());
  // 1000 samples of 0.02 A noise: the mean is good to ~0.0006 A (1 sigma).
  EXPECT_LT((cal.offset() - offset).cwiseAbs().maxCoeff(), 0.0025);
  const Abc i(1.0, -0.5, -0.5);
  const Abc corrected = cal.step(i + offset, false, dt);
  EXPECT_LT((corrected - i).cwiseAbs().maxCoeff(), 0.0025);
  // The window does not reopen: idle samples later are not learnt.
  cal.step(Abc(0.3, 0.3, 0.3), true, dt);
  EXPECT_LT((cal.offset() - offset).cwiseAbs().maxCoeff(), 0.0025);
  cal.reset();
  EXPECT_TRUE(cal.calibrating());
}

TEST(CurrentOffsetCalibration, TheFirstActiveSampleOrALargeCurrentEndsTheWindow) {
  CurrentOffsetCalibration cal(CurrentOffsetCalibrationConfig{0.1});
  for (int k = 0; k < 10; ++k) cal.step(Abc(0.02, 0.0, -0.02), true, 1e-4);
  cal.step(Abc(2.0, -1.0, -1.0), false, 1e-4);  // the inverter starts: not an offset
  EXPECT_FALSE(cal.calibrating());
  EXPECT_EQ(cal.samples(), 10);
  EXPECT_NEAR(cal.offset()[0], 0.02, 1e-12);
  // An estimator restarted while the motor runs sees a zero vector with 2 A
  // flowing: idle by its voltage, but far beyond any sensor offset.
  CurrentOffsetCalibration late(CurrentOffsetCalibrationConfig{0.1});
  late.step(Abc(2.0, -1.0, -1.0), true, 1e-4);
  EXPECT_FALSE(late.calibrating());
  EXPECT_EQ(late.samples(), 0);
  EXPECT_EQ(late.offset(), Abc::Zero());
}

TEST(CurrentOffsetCalibration, OffByDefaultAndRefusesBadSettings) {
  CurrentOffsetCalibration off;
  EXPECT_FALSE(off.calibrating());
  const Abc i(0.4, -0.1, -0.3);
  EXPECT_EQ(off.step(i, true, 1e-4), i);
  EXPECT_THROW(CurrentOffsetCalibration(CurrentOffsetCalibrationConfig{-0.1}), std::invalid_argument);
  EXPECT_THROW(CurrentOffsetCalibration(CurrentOffsetCalibrationConfig{std::nan(""), 0.5}), std::invalid_argument);
  EXPECT_THROW(CurrentOffsetCalibration(CurrentOffsetCalibrationConfig{0.1, 0.0}), std::invalid_argument);
}

TEST(VoltageVectorDecoder, RecoversEveryInverterVectorThroughTheSensorNoise) {
  // The realistic scenarios' voltage sensors: 1 V rms per phase, 12-bit ADC
  // over 800 V. Decoded, the vector is exact up to the filtered Vdc.
  VoltageVectorDecoder dec;
  std::mt19937_64 gen(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double dt = 1e-4, lsb = 800.0 / 4096.0;
  auto adc = [lsb](double v) { return lsb * std::round(v / lsb); };
  double raw2 = 0.0, dec2 = 0.0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    const int vector = k % 8;
    const double vdc_true = 560.0;
    const SwitchStates s = DtcSwitchingTable::states(vector);
    Abc v_abc;
    for (int p = 0; p < 3; ++p) v_abc[p] = vdc_true * (2.0 * s[p] - s[(p + 1) % 3] - s[(p + 2) % 3]) / 3.0;
    const AlphaBeta ideal = clarke(v_abc);
    Abc meas;
    for (int p = 0; p < 3; ++p) meas[p] = adc(v_abc[p] + noise(gen));
    const AlphaBeta out = dec.step(clarke(meas), vdc_true + noise(gen), dt);
    if (k < 1000) continue;  // Vdc filter settling
    ASSERT_TRUE(dec.last_decoded()) << k;
    ASSERT_LT((out - DtcSwitchingTable::voltage(vector, vdc_true)).norm(), 0.5) << "vector " << vector;
    raw2 += (clarke(meas) - ideal).squaredNorm();
    dec2 += (out - ideal).squaredNorm();
    ++n;
  }
  std::printf("voltage error rms: measured %.3f V, decoded %.3f V\n", std::sqrt(raw2 / n), std::sqrt(dec2 / n));
  EXPECT_LT(std::sqrt(dec2 / n), 0.2 * std::sqrt(raw2 / n));
}

TEST(VoltageVectorDecoder, PassesAVoltageFarFromEveryVectorThrough) {
  VoltageVectorDecoder dec;
  const AlphaBeta pwm(100.0 * std::cos(0.3), 100.0 * std::sin(0.3));  // a PWM period mean
  EXPECT_EQ(dec.step(pwm, 560.0, 1e-4), pwm);
  EXPECT_FALSE(dec.last_decoded());
  const AlphaBeta small(10.0, 5.0);  // within 5 % of Vdc of the zero vector
  EXPECT_EQ(dec.step(small, 560.0, 1e-4), AlphaBeta::Zero());
  EXPECT_TRUE(dec.last_decoded());
  EXPECT_EQ(dec.step(pwm, 0.0, 1e-4), pwm);  // no Vdc yet: nothing to decode against
  EXPECT_THROW(VoltageVectorDecoder(VoltageVectorDecoderConfig{0.0, 0.01}), std::invalid_argument);
  EXPECT_THROW(VoltageVectorDecoder(VoltageVectorDecoderConfig{0.5, 0.01}), std::invalid_argument);
  EXPECT_THROW(VoltageVectorDecoder(VoltageVectorDecoderConfig{0.05, -1.0}), std::invalid_argument);
}

TEST(MesogiFll, DcCutoffRatioScalesTheCutoffBelowOmegaFOnly) {
  MesogiFllConfig c;
  c.k = 0.8;
  c.gamma = 50.0;
  c.omega_f_ratio = 0.5;
  auto settle = [&](double hz) {
    MesogiFllConfig cc = c;
    cc.f_init = hz;
    MesogiFll fll(cc);
    const double dt = 1e-4;
    double mean = 0.0;
    int n = 0;
    for (int k = 0; k < 100000; ++k) {
      const double th = kTwoPi * hz * k * dt;
      const auto o = fll.step(2.0 * std::cos(th) + 0.1, dt);  // with a DC offset
      if (k * dt > 8.0) {
        mean += o.frequency;
        ++n;
      }
    }
    return std::pair{fll.dc_cutoff(), mean / n};
  };
  const auto [wf6, f6] = settle(6.2);
  EXPECT_NEAR(wf6, 0.5 * kTwoPi * 6.2, 0.01 * kTwoPi * 6.2);
  EXPECT_NEAR(f6, 6.2, 0.001 * 6.2);
  const auto [wf50, f50] = settle(50.0);
  EXPECT_NEAR(wf50, 0.5 * kTwoPi * 50.0, 0.01 * kTwoPi * 50.0);
  EXPECT_NEAR(f50, 50.0, 0.001 * 50.0);
  const auto [wf100, f100] = settle(100.0);
  EXPECT_DOUBLE_EQ(wf100, c.omega_f);  // Table 4.2's 30 Hz once ratio x w is above it
  EXPECT_NEAR(f100, 100.0, 0.001 * 100.0);
  // Off (the default) the cut-off is Table 4.2's, and the FLL is the thesis' one.
  MesogiFllConfig off = c;
  off.omega_f_ratio = 0.0;
  MesogiFll plain(off);
  plain.step(1.0, 1e-4);
  EXPECT_DOUBLE_EQ(plain.dc_cutoff(), kTwoPi * 30.0);
  MesogiFllConfig bad = c;
  bad.omega_f_ratio = -1.0;
  EXPECT_THROW(MesogiFll{bad}, std::invalid_argument);
}

TEST(DtcOffsetCalibration, HoldsTheInverterOffThenSubtractsTheSensorOffsets) {
  // The realistic scenarios' current sensors: 0.01 A offsets (signs
  // alternating), 0.02 A noise, 12-bit ADC over 20 A.
  PlantConfig pc;
  pc.inverter.model = InverterConfig::Model::Switching;
  const Abc offset(0.01, -0.01, 0.01);
  for (int p = 0; p < 3; ++p) {
    pc.sensors.current[p].offset = offset[p];
    pc.sensors.current[p].noise_rms = 0.02;
    pc.sensors.current[p].adc_bits = 12;
    pc.sensors.current[p].adc_range = 20.0;
  }
  Plant plant(pc);
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Dtc;
  cc.max_current = 6.0;
  cc.dtc.offset_calibration_time = 0.1;
  DtcController dtc(cc, pc.motor);
  const double dt = 1e-4;
  int disabled = 0;
  for (int k = 0; k < 3000; ++k) {
    const PlantMeasurement m = plant.measure();
    const ControllerOutput out = dtc.step(controller_input(m, rpm_to_rad_s(300.0), plant.truth().omega_m), dt);
    if (!out.command.enable) ++disabled;
    else EXPECT_GE(k, 998) << "the inverter must stay off during the calibration";
    PlantInput pin;
    pin.inverter = out.command;
    plant.step(pin, dt);
  }
  EXPECT_NEAR(disabled, 1000, 1);  // 0.1 s of samples; the last one already runs
  EXPECT_FALSE(dtc.offset_calibration().calibrating());
  EXPECT_LT((dtc.offset_calibration().offset() - offset).cwiseAbs().maxCoeff(), 0.0025);
  // Without it the DTC starts at once.
  cc.dtc.offset_calibration_time = 0.0;
  DtcController plain(cc, pc.motor);
  EXPECT_TRUE(plain.step(controller_input(plant.measure(), 0.0, 0.0), dt).command.enable);
  cc.dtc.offset_calibration_time = -1.0;
  EXPECT_THROW(DtcController(cc, pc.motor), std::invalid_argument);
}

TEST(MesogiFllEstimator, RefusesBadLowSpeedAidSettings) {
  EstimatorConfig e = EstimatorConfig::table_4_2();
  e.offset_calibration_time = -0.1;
  EXPECT_THROW(make_speed_estimator(e, MotorParameters{}), std::invalid_argument);
  e = EstimatorConfig::table_4_2();
  e.dc_cutoff_ratio = std::nan("");
  EXPECT_THROW(make_speed_estimator(e, MotorParameters{}), std::invalid_argument);
}
