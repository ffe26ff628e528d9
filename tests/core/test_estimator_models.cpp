// Flux/torque, slip-from-torque and MRAS checked against the steady state of
// the induction-motor equations (amplitude-invariant space vectors as peak
// phasors), computed independently here.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "drivebench/core/equivalent_circuit.hpp"
#include "drivebench/core/flux_estimator.hpp"
#include "drivebench/core/mras.hpp"
#include "drivebench/core/slip_estimator.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;
using cd = std::complex<double>;

namespace {
constexpr double kDt = 1e-4;

/// Steady state for a supply of peak phase voltage v_peak at signed pulsation ws and slip s.
/// Stator:  V = Rs Is + j ws Psi_s;  rotor: 0 = Rr Ir + j s ws Psi_r;
/// Psi_s = Ls Is + M Ir;  Psi_r = M Is + Lr Ir.
struct SteadyState {
  cd v, is, psi_s, psi_r;
  double ws, te, omega_m;
};

SteadyState steady(const MotorParameters& m, double v_peak, double ws, double s) {
  const cd j(0.0, 1.0);
  // Psi_r = M Is / (1 + j s ws Lr/Rr), Ir = (Psi_r - M Is)/Lr: everything per unit Is.
  const cd psi_r1 = m.M / (1.0 + j * s * ws * m.Lr / m.Rr);
  const cd ir1 = (psi_r1 - m.M) / m.Lr;
  const cd psi_s1 = m.Ls + m.M * ir1;
  const cd z = m.Rs + j * ws * psi_s1;
  SteadyState r;
  r.v = v_peak;
  r.is = r.v / z;
  r.psi_s = psi_s1 * r.is;
  r.psi_r = psi_r1 * r.is;
  r.ws = ws;
  r.te = 1.5 * m.pole_pairs * (std::conj(r.psi_s) * r.is).imag();
  r.omega_m = (1.0 - s) * ws / m.pole_pairs;
  return r;
}

/// The synthetic signals here are instantaneous voltages, not period means.
StatorFluxEstimatorConfig instantaneous_voltage(const MotorParameters& m) {
  StatorFluxEstimatorConfig c;
  c.Rs = m.Rs;
  c.pole_pairs = m.pole_pairs;
  c.voltage_period_mean = false;
  return c;
}

AlphaBeta at(cd phasor, double ws, double t) {
  const cd x = phasor * std::exp(cd(0.0, ws * t));
  return {x.real(), x.imag()};
}
}  // namespace

TEST(SteadyStateModel, TorqueAgreesWithTheEquivalentCircuit) {
  // Independent check of the helper: the per-phase RMS equivalent circuit.
  MotorParameters m;
  EquivalentCircuit ec(m);
  for (double s : {0.02, 0.05, 0.1}) {
    const double ws = kTwoPi * 50.0;
    const auto st = steady(m, 230.0 * std::sqrt(2.0), ws, s);
    EXPECT_NEAR(st.te, ec.at_speed(230.0, 50.0, st.omega_m).torque, 1e-6 * std::abs(st.te) + 1e-9) << s;
  }
}

TEST(StatorFlux, MagnitudeWithin2PercentDespite1PercentCurrentOffset) {
  MotorParameters m;
  const double ws = kTwoPi * 50.0;
  const auto st = steady(m, 230.0 * std::sqrt(2.0), ws, 0.05);
  const double i_peak = std::abs(st.is);
  StatorFluxEstimator est(instantaneous_voltage(m));
  double max_mag_err = 0.0, te_mean = 0.0;
  const int n_total = 6000, n_last = 200;
  for (int n = 1; n <= n_total; ++n) {
    const double t = n * kDt;
    Abc i = inverse_clarke(at(st.is, ws, t));
    i[0] += 0.01 * i_peak;  // 1 % sensor offsets
    i[1] -= 0.01 * i_peak;
    const auto o = est.step(at(st.v, ws, t), clarke(i), ws, kDt);
    if (n > n_total - n_last) {
      max_mag_err = std::max(max_mag_err, std::abs(o.magnitude - std::abs(st.psi_s)));
      te_mean += o.te / n_last;
    }
  }
  EXPECT_LT(max_mag_err / std::abs(st.psi_s), 0.02);
  EXPECT_NEAR(te_mean, st.te, 0.02 * st.te);
}

TEST(StatorFlux, ReverseRotationGivesNegativeTorque) {
  MotorParameters m;
  const double ws = -kTwoPi * 30.0;
  const auto st = steady(m, 140.0 * std::sqrt(2.0), ws, 0.05);  // motoring backwards
  ASSERT_LT(st.te, 0.0);
  StatorFluxEstimator est(instantaneous_voltage(m));
  StatorFluxOutput o;
  for (int n = 1; n <= 6000; ++n) o = est.step(at(st.v, ws, n * kDt), at(st.is, ws, n * kDt), std::abs(ws), kDt);
  EXPECT_NEAR(o.magnitude, std::abs(st.psi_s), 0.01 * std::abs(st.psi_s));
  EXPECT_NEAR(o.te, st.te, 0.01 * std::abs(st.te));
}

TEST(SlipEstimator, RecoversEquivalentCircuitSlipAtSeveralLoads) {
  MotorParameters m;
  SlipEstimator se(m);
  for (double f : {50.0, 25.0}) {
    for (double s : {0.005, 0.02, 0.05, 0.08}) {
      for (int dir : {1, -1}) {
        const double ws = dir * kTwoPi * f;
        const auto st = steady(m, 230.0 * std::sqrt(2.0) * f / 50.0, ws, s);
        const auto e = se.estimate(st.te, std::abs(st.psi_s), ws);
        EXPECT_NEAR(e.slip, s, 0.05 * s) << f << " Hz, s " << s << ", dir " << dir;
        EXPECT_NEAR(e.omega_m, st.omega_m, 0.05 * s * std::abs(ws) / m.pole_pairs);
        EXPECT_FALSE(e.beyond_breakdown);
      }
    }
  }
}

TEST(SlipEstimator, GeneratingNoLoadAndBreakdown) {
  MotorParameters m;
  SlipEstimator se(m);
  const double ws = kTwoPi * 50.0, psi = 1.0;
  EXPECT_DOUBLE_EQ(se.estimate(0.0, psi, ws).slip, 0.0);
  const auto st = steady(m, 230.0 * std::sqrt(2.0), ws, -0.03);  // generating
  EXPECT_NEAR(se.estimate(st.te, std::abs(st.psi_s), ws).slip, -0.03, 0.0015);
  // Breakdown: the largest torque at this flux is at w_sl = R'r/N'.
  const double t_max = se.torque(se.r_r_prime() / se.n_prime(), psi);
  const auto e = se.estimate(1.5 * t_max, psi, ws);
  EXPECT_TRUE(e.beyond_breakdown);
  EXPECT_NEAR(e.omega_sl, se.r_r_prime() / se.n_prime(), 1e-9);
}

TEST(Mras, SpeedWithin1PercentOnSteadyState) {
  MotorParameters m;
  for (double ws : {kTwoPi * 50.0, kTwoPi * 20.0, -kTwoPi * 35.0}) {
    for (double s : {0.02, 0.06}) {
      const auto st = steady(m, 230.0 * std::sqrt(2.0) * std::abs(ws) / (kTwoPi * 50.0), ws, s);
      Mras mras(m);
      MrasOutput o;
      // Fed the true stator flux, so this checks the MRAS alone.
      for (int n = 1; n <= 8000; ++n) o = mras.step(at(st.psi_s, ws, n * kDt), at(st.is, ws, n * kDt), kDt);
      EXPECT_NEAR(o.omega_m, st.omega_m, 0.01 * std::abs(st.omega_m)) << ws << " " << s;
    }
  }
}

namespace {
/// Full chain through make_speed_estimator on synthetic three-phase signals.
EstimatorOutput run_chain(EstimatorConfig::Kind kind, const SteadyState& st, double seconds, double dc_offset = 0.0) {
  MotorParameters m;
  EstimatorConfig c = EstimatorConfig::table_4_2(kind);
  auto est = make_speed_estimator(c, m);
  EstimatorOutput o;
  const int n_total = static_cast<int>(std::lround(seconds / kDt));
  for (int n = 1; n <= n_total; ++n) {
    const double t = n * kDt;
    EstimatorInput in;
    in.i_abc = inverse_clarke(at(st.is, st.ws, t));
    in.i_abc[0] += dc_offset;
    in.v_abc = inverse_clarke(at(st.v, st.ws, t));
    o = est->step(in, kDt);
  }
  return o;
}
}  // namespace

TEST(MesogiFllEstimator, SpeedFromTorqueSlipAtSeveralLoads) {
  MotorParameters m;
  for (double s : {0.02, 0.05, 0.08}) {
    for (double dir : {1.0, -1.0}) {
      const auto st = steady(m, 230.0 * std::sqrt(2.0), dir * kTwoPi * 50.0, s);
      const auto o = run_chain(EstimatorConfig::Kind::MesogiFll, st, 0.6, 0.02 * std::abs(st.is));
      ASSERT_TRUE(o.valid);
      EXPECT_EQ(o.direction, static_cast<int>(dir));
      EXPECT_NEAR(o.slip, s, 0.05 * s) << s << " " << dir;
      EXPECT_NEAR(o.omega_m, st.omega_m, 0.05 * s * kTwoPi * 50.0 / 2.0);
      EXPECT_NEAR(o.dc_offset, 0.02 * std::abs(st.is), 0.002 * std::abs(st.is));
      EXPECT_NEAR(std::abs(o.te), std::abs(st.te), 0.05 * std::abs(st.te));
    }
  }
}

TEST(MrasEstimator, SpeedWithin1PercentThroughTheFullChain) {
  MotorParameters m;
  for (double dir : {1.0, -1.0}) {
    const auto st = steady(m, 230.0 * std::sqrt(2.0) * 0.8, dir * kTwoPi * 40.0, 0.05);
    const auto o = run_chain(EstimatorConfig::Kind::Mras, st, 0.8);
    EXPECT_NEAR(o.omega_m, st.omega_m, 0.01 * std::abs(st.omega_m)) << dir;
    EXPECT_EQ(o.direction, static_cast<int>(dir));
  }
}

TEST(MesogiFllEstimator, RejectsNonFiniteVoltage) {
  MotorParameters m;
  EstimatorConfig c;
  c.kind = EstimatorConfig::Kind::MesogiFll;
  auto est = make_speed_estimator(c, m);
  EstimatorInput in;
  in.v_abc[2] = std::nan("");
  const auto o = est->step(in, kDt);
  EXPECT_EQ(o.rejected_samples, 1u);
  EXPECT_TRUE(std::isfinite(o.omega_m));
}
