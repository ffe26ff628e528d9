// Offline identification (thesis section 2.3) with the thesis' own numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "drivebench/core/motor_identification.hpp"

using namespace drivebench::core;

namespace {
IdentificationMeasurements thesis() {
  IdentificationMeasurements m;
  m.dc_voltage = 62.0;
  m.dc_current = 2.48;
  m.no_load_voltage = 230.0;
  m.no_load_reactive_power = 662.0;
  m.frequency = 50.0;
  m.stator_inductance_measured = 0.71;  // LCR meter
  m.no_load_sweep = {{30, 0.29, 24},   {50, 0.31, 36},   {80, 0.433, 51},  {120, 0.67, 72},
                     {160, 0.953, 94}, {200, 1.387, 122}, {220, 1.71, 145}};  // Table 2.1
  m.mechanical_loss = 21.0;
  m.blocked_voltage = 57.5;
  m.blocked_current = 2.48;
  m.blocked_power = 142.33;
  m.blocked_reactive_power = 185.5;
  m.deceleration_speed = 157.0;
  m.deceleration_slope = 57.12;
  m.deceleration_interval = 2.75;
  return m;
}
}  // namespace

// Tolerances: the thesis prints results rounded to the digits shown, so each
// check allows half a unit of the last printed digit (plus float noise),
// except Cf (see below).
TEST(Identification, ReproducesThesisSection23) {
  const auto r = identify_from_measurements(thesis());
  EXPECT_NEAR(r.Rs, 12.5, 0.005);     // 62 / 4.96 = 12.500
  EXPECT_NEAR(r.Req, 23.14, 0.005);   // 142.33 / 2.48^2 = 23.1416
  EXPECT_NEAR(r.Rr, 10.64, 0.005);    // 23.1416 - 12.5
  EXPECT_NEAR(r.Leq, 0.096, 0.0005);  // 185.5 / (3 * 314.16 * 2.0501) = 0.09600
  EXPECT_DOUBLE_EQ(r.Ls, 0.71);       // the measured value wins
  EXPECT_NEAR(r.M, 0.66, 0.005);      // sqrt(0.5041 - 0.0682) = 0.6603
  EXPECT_NEAR(r.J, 0.0023, 0.00005);  // 21 / (157 * 57.12) = 0.002342
  // 0.002342 / 2.75 = 0.000852: the thesis prints 0.0008 (one digit, truncated),
  // so a full unit of that digit is allowed.
  EXPECT_NEAR(r.Cf, 0.0008, 0.0001);
  EXPECT_FALSE(r.mechanical_loss_from_fit);
  EXPECT_DOUBLE_EQ(r.mechanical_loss, 21.0);
  EXPECT_NEAR(r.coupling, 0.66 / 0.71, 0.01);  // thesis k = 0.93
  EXPECT_DOUBLE_EQ(r.Lr, r.Ls);
}

TEST(Identification, NoLoadInductanceIsComputedNotCopied) {
  // 3 * 230^2 / (662 * 2 pi 50) = 158700 / 207973 = 0.7631 H (THESIS-NOTES: the
  // printed "0.70 H" does not follow from the printed inputs).
  auto m = thesis();
  const auto r = identify_from_measurements(m);
  EXPECT_NEAR(r.Ls_no_load, 0.763, 0.0005);
  EXPECT_FALSE(r.notes.empty());  // 7.5 % away from the LCR value: flagged
  m.stator_inductance_measured.reset();
  const auto r2 = identify_from_measurements(m);
  EXPECT_DOUBLE_EQ(r2.Ls, r2.Ls_no_load);
  // M follows the Ls used: sqrt(0.7631^2 - 0.0960 * 0.7631) = 0.7135
  EXPECT_NEAR(r2.M, std::sqrt(r2.Ls * r2.Ls - r2.Leq * r2.Ls), 1e-12);
  EXPECT_NEAR(r2.M, 0.7135, 0.0005);
}

TEST(Identification, LossLineFitOfTable21) {
  const auto r = identify_from_measurements(thesis());
  // P_f recomputed from P0 - Rs I0^2 matches the table's P_f column to its rounding.
  const double table_pf[] = {22.95, 34.8, 48.66, 66.39, 82.65, 97.96, 108.45};
  ASSERT_EQ(r.no_load_iron_mech_losses.size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) EXPECT_NEAR(r.no_load_iron_mech_losses[i], table_pf[i], 0.011) << i;
  // Least squares of Table 2.1 (THESIS-NOTES): about 0.00167 V0^2 + 33 W, not the printed 0.0019 V0^2 + 21.
  EXPECT_NEAR(r.loss_fit.slope, 0.00167, 0.00001);
  EXPECT_NEAR(r.loss_fit.intercept, 33.0, 0.5);
  ASSERT_EQ(r.loss_fit.residuals.size(), 7u);
  double sum = 0.0;
  for (double e : r.loss_fit.residuals) sum += e;
  EXPECT_NEAR(sum, 0.0, 1e-9);  // OLS residuals with an intercept sum to zero
  EXPECT_GT(r.loss_fit.r_squared, 0.9);  // 0.947: the curve bends (Fig 2.6)
  EXPECT_LT(r.loss_fit.r_squared, 1.0);  // the data are not exactly linear
  // User 21 W vs fit 33 W: noted.
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || n.find("mechanical_loss") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(Identification, MechanicalLossFromFitWhenNotSupplied) {
  auto m = thesis();
  m.mechanical_loss.reset();
  const auto r = identify_from_measurements(m);
  EXPECT_TRUE(r.mechanical_loss_from_fit);
  EXPECT_DOUBLE_EQ(r.mechanical_loss, r.loss_fit.intercept);
  EXPECT_NEAR(r.J, r.loss_fit.intercept / (157.0 * 57.12), 1e-12);
}

TEST(Identification, FitLineRecoversAnExactLine) {
  const auto f = fit_line({0, 1, 2, 3}, {1, 3, 5, 7});
  EXPECT_NEAR(f.slope, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept, 1.0, 1e-12);
  EXPECT_NEAR(f.rms_residual, 0.0, 1e-12);
  EXPECT_THROW(fit_line({1, 1}, {2, 3}), std::invalid_argument);
  EXPECT_THROW(fit_line({1}, {2}), std::invalid_argument);
}

namespace {
std::string failing_field(const IdentificationMeasurements& m) {
  try {
    identify_from_measurements(m);
  } catch (const IdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find(e.field), std::string::npos);  // message names the field
    return e.field;
  }
  return "";
}
}  // namespace

TEST(Identification, RefusesImpossibleInputsNamingTheField) {
  auto m = thesis();
  m.blocked_power = -1.0;
  EXPECT_EQ(failing_field(m), "blocked_power");

  m = thesis();
  m.dc_current = 0.0;
  EXPECT_EQ(failing_field(m), "dc_current");

  m = thesis();
  m.blocked_power = 20.0;  // Req = 3.25 ohm < Rs: negative Rr
  EXPECT_EQ(failing_field(m), "blocked_power");

  m = thesis();
  m.blocked_reactive_power = 2000.0;  // Leq = 1.035 H > Ls: M^2 < 0 (M^2 >= Ls Lr impossible coupling)
  EXPECT_EQ(failing_field(m), "blocked_reactive_power");

  m = thesis();
  m.no_load_sweep[2].power = -5.0;
  EXPECT_EQ(failing_field(m), "no_load_sweep[2].power");

  m = thesis();
  m.no_load_sweep[6].power = 30.0;  // below Rs I0^2 = 36.55 W
  EXPECT_EQ(failing_field(m), "no_load_sweep[6].power");

  m = thesis();
  m.mechanical_loss.reset();
  m.no_load_sweep.resize(1);
  EXPECT_EQ(failing_field(m), "no_load_sweep");

  m = thesis();
  m.deceleration_slope = std::nan("");
  EXPECT_EQ(failing_field(m), "deceleration_slope");
}

TEST(Identification, AppliesToMotorParameters) {
  const auto r = identify_from_measurements(thesis());
  MotorParameters base;
  base.Rs = 1.0;
  const auto p = r.apply_to(base);
  EXPECT_DOUBLE_EQ(p.Rs, r.Rs);
  EXPECT_DOUBLE_EQ(p.M, r.M);
  EXPECT_DOUBLE_EQ(p.rated_voltage, base.rated_voltage);
  EXPECT_TRUE(validate(p).empty());
}
