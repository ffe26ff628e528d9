// Run-time speed-feedback switch: availability checks with reasons,
// the scenario schedule, and the bumpless transfer of each strategy on the
// emulated bench (the strategy's command does not jump at the switch, and the
// drive keeps its speed).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/feedback_switch.hpp"
#include "drivebench/core/plant.hpp"

using namespace drivebench::core;

namespace {

FeedbackSources usable(double encoder, double estimate) {
  FeedbackSources s;
  s.encoder_speed = encoder;
  s.estimate_speed = estimate;
  s.estimator_present = true;
  s.have_estimate = true;
  s.estimate_valid = true;
  s.estimate_age = 1;
  return s;
}

std::unique_ptr<DriveController> vf() { return make_drive_controller(ControllerConfig{}, MotorParameters{}); }

}  // namespace

TEST(FeedbackSwitch, RefusesAnUnusableEstimateWithTheReason) {
  FeedbackSwitch sw(FeedbackSwitchConfig{SpeedFeedback::Encoder, {}, 100});
  auto ctrl = vf();
  auto ask = [&](FeedbackSources s) { return sw.request(SpeedFeedback::Estimator, s, *ctrl); };
  FeedbackSources s = usable(100.0, 101.0);
  s.estimator_present = false;
  auto r = ask(s);
  EXPECT_FALSE(r.answer.accepted);
  EXPECT_EQ(r.answer.reason, "no estimator runs in this deployment");
  EXPECT_EQ(r.answer.value, 0.0) << "the encoder stays in force";
  s = usable(100.0, 101.0);
  s.have_estimate = false;
  EXPECT_EQ(ask(s).answer.reason, "no estimate received yet");
  s = usable(100.0, 101.0);
  s.estimate_age = 101;
  EXPECT_NE(ask(s).answer.reason.find("101 steps old"), std::string::npos);
  s = usable(100.0, 101.0);
  s.estimate_valid = false;
  EXPECT_NE(ask(s).answer.reason.find("not valid"), std::string::npos);
  EXPECT_EQ(sw.active(), SpeedFeedback::Encoder);

  r = ask(usable(100.0, 101.0));
  EXPECT_TRUE(r.answer.accepted);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(r.answer.value, 1.0);
  EXPECT_DOUBLE_EQ(r.jump, 1.0);
  EXPECT_EQ(sw.active(), SpeedFeedback::Estimator);
  EXPECT_DOUBLE_EQ(sw.feedback(usable(100.0, 101.0)), 101.0);
  // Asking for what is in force is accepted without a change; the encoder is always available.
  EXPECT_FALSE(ask(usable(100.0, 101.0)).changed);
  FeedbackSources no_estimator = usable(100.0, 0.0);
  no_estimator.estimator_present = false;
  r = sw.request(SpeedFeedback::Encoder, no_estimator, *ctrl);
  EXPECT_TRUE(r.answer.accepted);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(sw.active(), SpeedFeedback::Encoder);
}

TEST(FeedbackSwitch, ScheduledChangesApplyOnceWhenDue) {
  FeedbackSwitch sw(FeedbackSwitchConfig{SpeedFeedback::Encoder, {{1.0, SpeedFeedback::Estimator}, {2.0, SpeedFeedback::Encoder}}, 100});
  auto ctrl = vf();
  const auto s = usable(10.0, 10.5);
  EXPECT_FALSE(sw.step(0.9999, s, *ctrl).has_value());
  auto c = sw.step(1.0, s, *ctrl);
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(c->changed);
  EXPECT_FALSE(sw.step(1.5, s, *ctrl).has_value()) << "each change once";
  EXPECT_EQ(sw.active(), SpeedFeedback::Estimator);
  ASSERT_TRUE(sw.step(2.5, s, *ctrl).has_value());
  EXPECT_EQ(sw.active(), SpeedFeedback::Encoder);
  sw.reset();
  EXPECT_EQ(sw.active(), SpeedFeedback::Encoder);
  EXPECT_THROW(FeedbackSwitch(FeedbackSwitchConfig{SpeedFeedback::Encoder, {{2.0, SpeedFeedback::Estimator}, {1.0, SpeedFeedback::Encoder}}, 100}),
               std::invalid_argument);
  EXPECT_EQ(parse_speed_feedback("estimator"), SpeedFeedback::Estimator);
  EXPECT_EQ(parse_speed_feedback("0"), SpeedFeedback::Encoder);
  EXPECT_FALSE(parse_speed_feedback("sensorless").has_value());
}

namespace {

struct SwitchRun {
  double command_jump = 0.0;   ///< |command after - command before| at the switch (V/f: rad/s; DTC/FOC: N m)
  double command_step = 0.0;   ///< largest step-to-step change of the command in the 0.1 s before the switch
  double min_rpm = 1e9, max_rpm = -1e9;  ///< true speed after the switch
};

/// Runs the strategy on the bench at 1000 rpm, 1 N m with encoder feedback,
/// (averaged inverter: V/f and FOC), then at t_switch switches to a synthetic "estimate" reading 1 % high (what
/// a fixed-slip estimate typically does), with or without the bumpless transfer.
SwitchRun run_switch(ControllerConfig cc, bool bumpless, double t_end = 2.5) {
  PlantConfig pc;
  Plant plant(pc);
  auto ctrl = make_drive_controller(cc, pc.motor);
  FeedbackSwitch sw(FeedbackSwitchConfig{SpeedFeedback::Encoder, {}, 100});
  const double dt = 1e-4, t_switch = 1.5;
  const bool vf = cc.kind == ControllerConfig::Kind::Vf;
  SwitchRun r;
  double prev = 0.0;
  bool switched = false;
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const PlantMeasurement m = plant.measure();
    // The true speed stands in for the encoder here: its 4096-line quantisation
    // would step the command by as much as the offset under test.
    const double w = plant.truth().omega_m;
    const FeedbackSources s = usable(w, 1.01 * w);
    bool now = false;
    if (!switched && t >= t_switch) {
      if (bumpless) {
        EXPECT_TRUE(sw.request(SpeedFeedback::Estimator, s, *ctrl).answer.accepted);
      } else {
        FeedbackSwitch plain(FeedbackSwitchConfig{SpeedFeedback::Estimator, {}, 100});
        sw = plain;  // the source changes, the strategy is not told
      }
      switched = now = true;
    }
    const ControllerInput in = controller_input(m, rpm_to_rad_s(1000.0), sw.feedback(s));
    const ControllerOutput out = ctrl->step(in, dt);
    const double command = vf ? out.omega_s : out.torque_reference;
    if (now) r.command_jump = std::abs(command - prev);
    if (!switched && t > t_switch - 0.1 && k > 0) r.command_step = std::max(r.command_step, std::abs(command - prev));
    prev = command;
    PlantInput pin;
    pin.inverter = out.command;
    pin.load_torque = 1.0;
    plant.step(pin, dt);
    if (switched) {
      const double rpm = rad_s_to_rpm(plant.truth().omega_m);
      r.min_rpm = std::min(r.min_rpm, rpm);
      r.max_rpm = std::max(r.max_rpm, rpm);
    }
  }
  return r;
}

void expect_bumpless(const ControllerConfig& cc, const char* what) {
  const SwitchRun smooth = run_switch(cc, true);
  const SwitchRun rough = run_switch(cc, false);
  // Without the transfer the command steps by (p - kp) or kp times the 10.5 rpm
  // offset; with it, by no more than its ordinary step-to-step change.
  EXPECT_GT(rough.command_jump, 5.0 * std::max(smooth.command_jump, 1e-6)) << what;
  EXPECT_LE(smooth.command_jump, 2.0 * smooth.command_step + 1e-3) << what;
  // The loop then settles on the estimate (true speed 1 % low): within the 2 % band throughout.
  EXPECT_GT(smooth.min_rpm, 980.0) << what;
  EXPECT_LT(smooth.max_rpm, 1020.0) << what;
}

}  // namespace

TEST(FeedbackSwitch, VfTransferIsBumpless) {
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Vf;
  expect_bumpless(cc, "V/f");
}

TEST(FeedbackSwitch, FocTransferIsBumpless) {
  ControllerConfig cc;
  cc.kind = ControllerConfig::Kind::Foc;
  expect_bumpless(cc, "FOC");
}
