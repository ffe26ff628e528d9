// Inverter disabled (trip or enable = false): the phase currents freewheel
// through the anti-parallel diodes into the DC link until they reach zero,
// then the stator is open and the shaft coasts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "drivebench/core/inverter.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

constexpr double kDt = 1e-4;    // 10 kHz control period
constexpr double kFine = 1e-6;  // control period used to observe the freewheel interval

// Thesis motor on the default 560 V DC link, rated load (0.55 kW at 1390 rpm = 3.78 N m).
PlantConfig rated_config() {
  PlantConfig c;
  c.load.kind = LoadModelConfig::Kind::Ideal;
  c.protection.max_current = 40.0;  // the DOL start used to reach rated speed draws far more than rated
  return c;
}

// 225 V RMS, 50 Hz, SVPWM (linear up to 560 / sqrt(3) = 323 V peak).
InverterCommand supply(double t, double vdc) {
  const double a = std::sqrt(2.0) * 225.0, th = kTwoPi * 50.0 * (t + 0.5 * kDt);
  InverterCommand c;
  c.enable = true;
  c.duty = svpwm_duty(inverse_clarke(AlphaBeta{a * std::cos(th), a * std::sin(th)}), vdc);
  return c;
}

constexpr double kRatedLoad = 3.78;

void run_supplied(Plant& plant, double seconds, double load) {
  for (long k = 0, n = std::lround(seconds / kDt); k < n; ++k) {
    PlantInput in;
    in.inverter = supply(plant.truth().t, plant.config().inverter.vdc);
    in.load_torque = load;
    plant.step(in, kDt);
  }
}

// A plant at rated speed and load, in steady state.
Plant rated_plant(PlantConfig c = rated_config()) {
  Plant plant(c);
  run_supplied(plant, 1.5, kRatedLoad);
  return plant;
}

struct Sample {
  Abc i;             // phase currents at the end of the step, A
  Abc v;             // measured phase voltages (mean over the step), V
  double t, e_fw, w_mag, p_cu, p_mech;
};

Sample sample(const Plant& plant) {
  const auto m = plant.measure();
  const auto tr = plant.truth();
  Sample s;
  s.i = m.i_abc;
  s.v = m.v_abc;
  s.t = tr.t;
  s.e_fw = tr.e_freewheel;
  const auto& p = plant.config().motor;
  // Stored magnetic energy and copper losses from the truth (amplitude-invariant: 3/4, 3/2).
  s.w_mag = 0.75 * (tr.psi_s.dot(tr.i_s) + tr.psi_r.dot(tr.i_r));
  s.p_cu = 1.5 * (p.Rs * tr.i_s.squaredNorm() + p.Rr * tr.i_r.squaredNorm());
  s.p_mech = tr.te * tr.omega_m;
  return s;
}

// Disables the inverter (enable = false, like a trip) and records fine steps.
std::vector<Sample> disable_and_record(Plant& plant, double seconds, double load) {
  std::vector<Sample> out{sample(plant)};
  for (long k = 0, n = std::lround(seconds / kFine); k < n; ++k) {
    PlantInput in;
    in.inverter.enable = false;
    in.load_torque = load;
    plant.step(in, kFine);
    out.push_back(sample(plant));
  }
  return out;
}

// A blocked phase of a conducting pair carries the rounding residual of the
// alpha-beta -> abc conversion (~1e-17 A), nine orders below the signal.
constexpr double kResidual = 1e-12;  // A

double sigma_ls(const MotorParameters& p) { return p.Ls - p.M * p.M / p.Lr; }

}  // namespace

TEST(PlantFreewheel, CurrentsDecayMonotonicallyToZeroWithinLeakageBound) {
  Plant plant = rated_plant();
  const auto& p = plant.config().motor;
  const double vdc = plant.config().inverter.vdc;
  const Abc i_trip = plant.measure().i_abc;
  const double i_peak = plant.truth().i_s.norm();
  // Rated operation (nameplate 1.43 A RMS in star = 2.02 A peak).
  ASSERT_GT(i_peak, 1.8);
  ASSERT_LT(i_peak, 2.5);
  // Back-EMF seen by the stator: M/Lr d psi_r/dt ~ M/Lr omega_r |psi_r|.
  const auto tr0 = plant.truth();
  const double emf = p.M / p.Lr * p.pole_pairs * tr0.omega_m * tr0.psi_r.norm();

  const auto s = disable_and_record(plant, 3e-3, kRatedLoad);
  // Each phase: |i| never grows and never changes sign; zero exactly at the end.
  double t_zero = -1.0;
  for (std::size_t j = 1; j < s.size(); ++j) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::fabs(s[j].i[k]), std::fabs(s[j - 1].i[k]) + kResidual) << "phase " << k << " at " << s[j].t;
      EXPECT_GE(s[j].i[k] * std::copysign(1.0, i_trip[k]), -kResidual) << "phase " << k << " changed sign at " << s[j].t;
    }
    if (t_zero < 0.0 && s[j].i.cwiseAbs().maxCoeff() == 0.0) t_zero = s[j].t - s[0].t;
  }
  ASSERT_GT(t_zero, 0.0) << "currents never reached exactly zero";
  for (std::size_t j = 0; j < s.size(); ++j)
    if (s[j].t - s[0].t >= t_zero) EXPECT_EQ(s[j].i.cwiseAbs().maxCoeff(), 0.0);
  // Order of magnitude: the leakage inductance sigma Ls = Ls - M^2/Lr carries
  // the current; the diodes put about Vdc (minus the back-EMF) across it:
  // t ~ sigma Ls I / (Vdc - E). A snap to zero would give t_zero = one step.
  const double t_est = sigma_ls(p) * i_peak / (vdc - emf);
  EXPECT_GT(t_zero, 0.5 * t_est);
  EXPECT_LT(t_zero, 1.5 * t_est);
  EXPECT_LT(t_zero, 1e-3);  // "a few hundred microseconds" at the thesis parameters
  std::cout << "t_zero " << t_zero * 1e6 << " us, estimate " << t_est * 1e6 << " us, I " << i_peak << " A, E "
            << emf << " V\n";
}

TEST(PlantFreewheel, PhaseVoltagesAreDiodeClampedLevels) {
  Plant plant = rated_plant();
  const double vdc = plant.config().inverter.vdc;
  const auto s = disable_and_record(plant, 2e-3, kRatedLoad);
  int three = 0, two = 0, open = 0;
  for (std::size_t j = 1; j < s.size(); ++j) {
    const Abc &a = s[j - 1].i, &b = s[j].i, &v = s[j].v;
    int on = 0;
    bool steady = true;  // same conduction state at both ends of the step
    for (int k = 0; k < 3; ++k) {
      const bool c0 = std::fabs(a[k]) > kResidual, c1 = std::fabs(b[k]) > kResidual;
      on += c1;
      steady = steady && c0 == c1;
    }
    if (!steady) continue;
    if (on == 3) {
      // Legs at 0 (positive current, lower diode) or Vdc (negative, upper diode), star point floating.
      Abc leg;
      for (int k = 0; k < 3; ++k) leg[k] = b[k] > 0.0 ? 0.0 : vdc;
      const Abc expect = leg - Abc::Constant(leg.mean());
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[k], expect[k], 1e-9 * vdc) << "phase " << k << " at " << s[j].t;
      ++three;
    } else if (on == 2) {
      int x = -1, y = -1;
      for (int k = 0; k < 3; ++k)
        if (std::fabs(b[k]) > kResidual) (x < 0 ? x : y) = k;
      // i_x = -i_y; the conducting pair sees the whole DC link, opposing its current.
      EXPECT_NEAR(b[x], -b[y], 1e-9);
      const double expect = (b[x] > 0.0 ? 0.0 : vdc) - (b[y] > 0.0 ? 0.0 : vdc);
      EXPECT_NEAR(v[x] - v[y], expect, 1e-9 * vdc) << "at " << s[j].t;
      EXPECT_EQ(std::fabs(expect), vdc);
      ++two;
    } else if (on == 0) {
      // Open stator: the back-EMF, with no common mode and inside the DC link.
      EXPECT_NEAR(v.sum(), 0.0, 1e-9);
      EXPECT_LT(v.maxCoeff() - v.minCoeff(), vdc);
      ++open;
    }
  }
  // The interval really passes through each conduction state.
  EXPECT_GT(three, 10);
  EXPECT_GT(two, 10);
  EXPECT_GT(open, 10);
}

TEST(PlantFreewheel, EnergyReturnedToDcLinkBalancesMagneticEnergyAndLosses) {
  Plant plant = rated_plant();
  const double vdc = plant.config().inverter.vdc;
  const auto s = disable_and_record(plant, 2e-3, kRatedLoad);
  // The diodes' energy from the recorded currents: i_dc = sum of the negative phase
  // currents (upper diodes into the + rail); trapezoid over the fine steps.
  double e_meas = 0.0, e_cu = 0.0, e_mech = 0.0;
  auto i_dc = [](const Abc& i) { return -(i.array().min(0.0)).sum(); };
  for (std::size_t j = 1; j < s.size(); ++j) {
    const double h = s[j].t - s[j - 1].t;
    e_meas += 0.5 * h * vdc * (i_dc(s[j - 1].i) + i_dc(s[j].i));
    e_cu += 0.5 * h * (s[j - 1].p_cu + s[j].p_cu);
    e_mech += 0.5 * h * (s[j - 1].p_mech + s[j].p_mech);
  }
  const double e_plant = s.back().e_fw - s.front().e_fw;
  const double dw_mag = s.front().w_mag - s.back().w_mag;
  // A trip must actually return a sizeable energy (a snap to zero returns nothing).
  ASSERT_GT(e_plant, 0.2);
  // Returned = magnetic energy drop - copper losses - mechanical work done meanwhile.
  EXPECT_NEAR(e_plant, dw_mag - e_cu - e_mech, 0.01 * e_plant);
  EXPECT_NEAR(e_plant, e_meas, 0.01 * e_plant);
  std::cout << "returned " << e_plant << " J, from currents " << e_meas << " J, dW_mag " << dw_mag << " J, copper "
            << e_cu << " J, mech " << e_mech << " J\n";
}

TEST(PlantFreewheel, ZeroCrossingsResolvedWithinSubSteps) {
  // The same freewheel stepped at the 10 kHz control period (4 sub-steps of
  // 25 us, crossings located inside them) and at 1 us: same end state.
  Plant coarse = rated_plant(), fine = rated_plant();
  for (int k = 0; k < 10; ++k) {
    PlantInput in;
    in.inverter.enable = false;
    in.load_torque = kRatedLoad;
    coarse.step(in, kDt);
  }
  disable_and_record(fine, 10 * kDt, kRatedLoad);
  const auto a = coarse.truth(), b = fine.truth();
  ASSERT_NEAR(a.t, b.t, 1e-9);
  EXPECT_EQ(a.i_s.norm(), 0.0);
  EXPECT_NEAR(a.e_freewheel, b.e_freewheel, 1e-6 * b.e_freewheel);
  EXPECT_NEAR((a.psi_r - b.psi_r).norm(), 0.0, 1e-7 * b.psi_r.norm());
  EXPECT_NEAR(a.omega_m, b.omega_m, 1e-7 * b.omega_m);
}

TEST(PlantFreewheel, MotorThenCoastsPerInertiaAndFriction) {
  Plant plant = rated_plant();
  const auto& p = plant.config().motor;
  disable_and_record(plant, 2e-3, 0.0);  // the freewheel interval, no load
  ASSERT_EQ(plant.truth().i_s.norm(), 0.0);
  const double w0 = plant.truth().omega_m;
  const double psi0 = plant.truth().psi_r.norm();
  for (int k = 0; k < 2000; ++k) {  // 0.2 s
    PlantInput in;
    in.inverter.enable = false;
    plant.step(in, kDt);
  }
  const auto tr = plant.truth();
  EXPECT_EQ(tr.te, 0.0);
  EXPECT_EQ(tr.i_s.norm(), 0.0);
  EXPECT_NEAR(tr.omega_m, w0 * std::exp(-0.2 * p.Cf / p.J), 1e-6 * w0);
  EXPECT_NEAR(tr.psi_r.norm(), psi0 * std::exp(-0.2 * p.Rr / p.Lr), 1e-4 * psi0);
}

TEST(PlantFreewheel, OverCurrentTripFreewheelsAndLatches) {
  // Soft start (V/f ramp to 225 V 50 Hz in 1 s) so that a limit of 1.3 x the
  // rated peak holds until a 2 x rated load step.
  PlantConfig c = rated_config();
  c.protection.max_current = 1.3 * 2.07;
  Plant plant(c);
  for (int k = 0; k < 15000; ++k) {
    const double t = plant.truth().t, f = std::min(50.0, 2.0 + 48.0 * t);
    const double a = std::sqrt(2.0) * 225.0 * f / 50.0, th = kTwoPi * (f * t - 24.0 * std::pow(std::min(t, 1.0), 2));
    PlantInput in;
    in.inverter.enable = true;
    in.inverter.duty = svpwm_duty(inverse_clarke(AlphaBeta{a * std::cos(th), a * std::sin(th)}), c.inverter.vdc);
    in.load_torque = kRatedLoad * std::min(1.0, t);
    plant.step(in, kDt);
  }
  ASSERT_EQ(plant.measure().faults, 0u);
  bool tripped = false;
  Abc i_trip = Abc::Zero();
  for (int k = 0; k < 2000 && !tripped; ++k) {
    PlantInput in;
    in.inverter = supply(plant.truth().t, c.inverter.vdc);
    in.load_torque = 2.0 * kRatedLoad;
    plant.step(in, kDt);
    if (plant.measure().faults & kFaultOverCurrent) {
      tripped = true;
      i_trip = plant.measure().i_abc;
    }
  }
  ASSERT_TRUE(tripped);
  EXPECT_FALSE(plant.measure().inverter_enabled);
  // Disabled within the period, but the current has a finite slope: not yet zero.
  EXPECT_GT(i_trip.cwiseAbs().maxCoeff(), 0.1);
  for (int k = 0; k < 20; ++k) {  // 2 ms with enable requested: latched, refused
    PlantInput in;
    in.inverter = supply(plant.truth().t, c.inverter.vdc);
    plant.step(in, kDt);
    const Abc i = plant.measure().i_abc;
    for (int j = 0; j < 3; ++j) EXPECT_GE(i[j] * std::copysign(1.0, i_trip[j]), -kResidual) << "phase " << j << " changed sign";
    EXPECT_FALSE(plant.measure().inverter_enabled);
  }
  EXPECT_EQ(plant.measure().i_abc.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(plant.truth().e_freewheel, 0.0);
}
