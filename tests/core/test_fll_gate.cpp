// The FLL's DC hold (sogi.hpp, SogiFll): hold the frequency on a DC-only
// input (DC magnetisation before a FOC/DTC start) instead of sliding to f_min,
// where the output-amplitude gate froze it for good once the motor turned
// (`foc-speed-steps` read ~99 % estimator error). Also on the plant with the
// FOC controller that exposed it, and a 1 Hz start that must stay free to climb.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/mesogi_fll.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/sogi.hpp"
#include "drivebench/core/speed_estimator.hpp"

using namespace drivebench::core;

namespace {
constexpr double kDt = 1e-4;

/// 0.3 s of DC (amplitude dc), then a 1.5 A cosine at f_ac; returns the FLL
/// frequency at the end of the DC part and at the end, and whether the FLL was
/// gated over the last 0.2 s of the DC part.
template <class Fll>
struct DcThenAc {
  double f_after_dc = 0.0, f_end = 0.0;
  bool gated_during_dc = true;
  DcThenAc(Fll& fll, double dc, double f_ac, double ac_seconds) {
    for (int n = 0; n < 3000; ++n) {
      const auto o = fll.step(dc, kDt);
      if (n >= 1000) gated_during_dc = gated_during_dc && o.gated;
      f_after_dc = o.frequency;
    }
    double theta = 0.0;
    const int n_ac = static_cast<int>(std::lround(ac_seconds / kDt));
    for (int n = 0; n < n_ac; ++n) {
      theta += kTwoPi * f_ac * kDt;
      f_end = fll.step(1.5 * std::cos(theta), kDt).frequency;
    }
  }
};
}  // namespace

TEST(FllGate, SogiFllHoldsItsFrequencyOnDcAndReacquiresAfterwards) {
  SogiFllConfig c;  // chapter 3: k 0.4, Gamma 40, f_init 50 Hz
  SogiFll fll(c);
  const DcThenAc<SogiFll> r(fll, 1.4, 40.0, 0.5);
  EXPECT_TRUE(r.gated_during_dc);
  EXPECT_GT(r.f_after_dc, 10.0);  // held, not slid down to f_min (0.5 Hz)
  EXPECT_NEAR(r.f_end, 40.0, 0.05);
}

TEST(FllGate, MesogiFllHoldsOnDcAndReacquiresAfterwards) {
  MesogiFll fll(MesogiFllConfig{});
  const DcThenAc<MesogiFll> r(fll, 1.4, 40.0, 0.5);
  EXPECT_TRUE(r.gated_during_dc);
  EXPECT_GT(r.f_after_dc, 10.0);
  EXPECT_NEAR(r.f_end, 40.0, 0.05);
}

TEST(FllGate, SogiFllStartingAt1HzClimbsWithTheInput) {
  // vf-reduced-speed starts the FLL at 1 Hz: a slowly rising few-Hz current
  // looks DC-dominated to the hold, which must not stop the climb.
  SogiFllConfig c;
  c.f_init = 1.0;
  SogiFll fll(c);
  double theta = 0.0, f = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const double fin = std::min(20.0, 1.0 + 19.0 * n / 10000.0);  // 1 -> 20 Hz in 1 s, then held
    theta += kTwoPi * fin * kDt;
    f = fll.step(1.5 * std::cos(theta), kDt).frequency;
  }
  EXPECT_NEAR(f, 20.0, 0.05);
}

TEST(FllGate, SmallNoiseAloneStaysGated) {
  // A dead-band of the gate must survive: 10 mA of (deterministic) ripple is no signal.
  SogiFll fll(SogiFllConfig{});
  SogiFllOutput o;
  for (int n = 0; n < 5000; ++n) o = fll.step(0.01 * std::sin(0.37 * n) + 0.005 * std::cos(1.91 * n), kDt);
  EXPECT_TRUE(o.gated);
  EXPECT_DOUBLE_EQ(o.frequency, 50.0);
}

namespace {
/// Runs a SOGI-FLL from a clamp (f_init = f_min or f_max) on amp * cos(2 pi f_in t);
/// returns the frequency at the end and the first time it came within 10 % of f_in.
struct FromClamp {
  double f_end = 0.0, t_within_10pct = -1.0;
  FromClamp(SogiFllConfig c, bool from_min, double f_in, double amp, double seconds) {
    c.f_init = from_min ? c.f_min : c.f_max;
    SogiFll fll(c);
    double theta = 0.0;
    const int n_total = static_cast<int>(std::lround(seconds / kDt));
    for (int n = 1; n <= n_total; ++n) {
      theta += kTwoPi * f_in * kDt;
      f_end = fll.step(amp * std::cos(theta), kDt).frequency;
      if (t_within_10pct < 0.0 && std::abs(f_end - f_in) < 0.1 * f_in) t_within_10pct = n * kDt;
    }
  }
};
}  // namespace

// An FLL at f_min (0.5 Hz) passes 0.4 % of a 50 Hz input: the output-amplitude
// gate froze it there for good. The output gate now opens once the input has
// carried signal for a net 0.25 s, and the normalised gain's floor is relative
// to the input, so it climbs back in a few 1 / Gamma after that, for a large
// and for a small (2 x min_amplitude) input.
TEST(FllGate, SogiFllRecoversFromFminTo50Hz) {
  for (const SogiFllConfig& c : {SogiFllConfig{}, SogiFllConfig::table_4_2()})
    for (double amp : {1.5, 0.1}) {
      SCOPED_TRACE("k " + std::to_string(c.k) + ", amplitude " + std::to_string(amp));
      const FromClamp r(c, true, 50.0, amp, 1.0);
      EXPECT_GT(r.t_within_10pct, 0.0);
      EXPECT_LT(r.t_within_10pct, 0.35);  // the gate opens after 0.25 s of input
      EXPECT_NEAR(r.f_end, 50.0, 0.01);
    }
}

// An FLL at f_max (200 Hz) sees a 5 Hz input through its 30 Hz DC estimate as
// a slowly swinging DC, and the DC hold kept it from coming down (for good at
// 0.1 A). A DC estimate that changes sign now opens the hold.
TEST(FllGate, SogiFllRecoversFromFmaxTo5Hz) {
  for (const SogiFllConfig& c : {SogiFllConfig{}, SogiFllConfig::table_4_2()})
    for (double amp : {1.5, 0.1}) {
      SCOPED_TRACE("k " + std::to_string(c.k) + ", amplitude " + std::to_string(amp));
      const FromClamp r(c, false, 5.0, amp, 2.5);
      EXPECT_GT(r.t_within_10pct, 0.0);
      // Before the fix it never came down at 0.1 A. The slowest case (k 0.4, 0.1 A) takes
      // about 0.74 s: the small input's DC estimate changes sign less often.
      EXPECT_LT(r.t_within_10pct, 1.0);
      EXPECT_NEAR(r.f_end, 5.0, 0.05);
    }
}

// vf-reverse: the phase current's frequency falls from 33 Hz through 0 and
// rises again (a reversal seen on one phase), with the magnetising current
// never vanishing. The FLL follows it down to f_min; the SOGI then holds the
// energy caught on the way down and rings at f_min for seconds (decay
// k w_min / 2), which kept e * beta from pulling it back up: in vf-reverse it
// sat at 0.5-2 Hz for 1.7 s. The ringing now decays at Gamma while on the clamp.
TEST(FllGate, SogiFllClimbsBackAfterTheInputPassedThroughZeroHz) {
  for (const SogiFllConfig& c : {SogiFllConfig{}, SogiFllConfig::table_4_2()}) {
    SCOPED_TRACE("k " + std::to_string(c.k));
    SogiFllConfig cc = c;
    cc.f_init = 33.0;
    SogiFll fll(cc);
    const double dt = 1e-4, f0 = 33.0;
    double theta = 0.0, t_back = -1.0, f_end = 0.0;
    for (int k = 0; k < 30000; ++k) {  // 3 s: 1 s at 33 Hz, 0.5 s ramp through 0 Hz, 1.5 s at 33 Hz
      const double t = k * dt;
      const double f = t < 1.0 ? f0 : (t < 1.5 ? f0 * (1.0 - 4.0 * (t - 1.0)) : -f0);
      theta += kTwoPi * f * dt;
      const auto o = fll.step(1.5 * std::cos(theta) + 0.01, dt);
      if (t > 1.5 && t_back < 0.0 && std::abs(o.frequency - f0) < 0.02 * f0) t_back = t - 1.5;
      f_end = o.frequency;
    }
    std::printf("k %.1f: back within 2 %% %.3f s after the input reached 33 Hz, f_end %.2f Hz\n", c.k, t_back, f_end);
    EXPECT_GT(t_back, 0.0);
    EXPECT_LT(t_back, 0.8);  // 0.62 s (k 0.4) and 0.28 s (k 0.8); 1.33 and 0.94 s before
    EXPECT_NEAR(f_end, f0, 0.02 * f0);
  }
}

// foc-speed-steps: FOC magnetises the motor with DC before it turns, with the
// default SOGI-FLL estimator (k 0.4, Gamma 40) running alongside on the same
// measurements. The fixed-slip estimate must track the 1200 rpm hold.
TEST(FllGate, SogiFllEstimatorTracksAFocStartWithDcMagnetisation) {
  PlantConfig pc;  // averaged inverter, 560 V, powder brake, like the scenario
  pc.protection.max_current = 12.0;
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Foc;
  cc.max_current = 6.0;
  Plant plant(pc);
  auto ctrl = make_drive_controller(cc, pc.motor);
  auto est = make_speed_estimator(EstimatorConfig{}, pc.motor);
  double sum_err = 0.0, sum_true = 0.0;
  bool gated_while_magnetising = false;
  const int n_total = 20000;  // 2 s
  for (int k = 0; k < n_total; ++k) {
    const PlantMeasurement m = plant.measure();
    const EstimatorInput ein = estimator_input(m);
    const EstimatorOutput e = est->step(ein, kDt);
    const double w = plant.truth().omega_m;
    // Before the rotor moves (DC magnetisation with current flowing) the estimate is not valid.
    if (std::abs(w) < 1e-3 && m.i_abc.norm() > 0.5 && !e.valid) gated_while_magnetising = true;
    if (k >= 10000) {
      sum_err += e.omega_m - w;
      sum_true += w;
    }
    const ControllerInput cin = controller_input(m, rpm_to_rad_s(1200.0), m.encoder_speed);
    PlantInput pin;
    pin.inverter = ctrl->step(cin, kDt).command;
    pin.load_torque = 1.0;
    plant.step(pin, kDt);
  }
  EXPECT_TRUE(gated_while_magnetising);
  ASSERT_GT(sum_true, 0.0);
  // Fixed slip 0.02 against the true slip at 1 N m (~1.9 %): well within 1 %.
  EXPECT_LT(std::abs(sum_err / sum_true), 0.01);
}
