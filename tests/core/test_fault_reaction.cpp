// The controller's fault reaction and the plant's command screen.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/core/command_screen.hpp"
#include "drivebench/core/fault_reaction.hpp"

using namespace drivebench::core;

namespace {
FaultReactionConfig sensorless(FaultReactionConfig::OnMissingEstimate on) {
  FaultReactionConfig c;
  c.estimator_feedback = true;
  c.estimate_timeout_steps = 5;
  c.on_missing_estimate = on;
  return c;
}
}  // namespace

TEST(FaultReaction, MissingEstimateDisablesAndLatchesUntilClear) {
  FaultReaction f(sensorless(FaultReactionConfig::OnMissingEstimate::Disable));
  // Estimates up to step 10, then none.
  for (std::uint64_t k = 0; k <= 10; ++k) {
    const auto o = f.step({k, 0, k > 0, k > 0 ? k - 1 : 0});
    ASSERT_TRUE(o.run);
    ASSERT_TRUE(o.use_estimate);
    ASSERT_EQ(o.event, FaultReactionEvent::None);
  }
  FaultReactionOutput o;
  std::uint64_t k = 11;
  for (; k < 30; ++k) {
    o = f.step({k, 0, true, 9});
    if (o.event != FaultReactionEvent::None) break;
    ASSERT_TRUE(o.run) << k;
  }
  EXPECT_EQ(o.event, FaultReactionEvent::EstimateLost);
  EXPECT_EQ(k, 15u) << "age 6 > 5 steps";
  EXPECT_FALSE(o.run);
  // The estimate comes back: still latched.
  o = f.step({k + 1, 0, true, k});
  EXPECT_FALSE(o.run);
  EXPECT_EQ(o.event, FaultReactionEvent::None);
  f.clear();
  o = f.step({k + 2, 0, true, k + 1});
  EXPECT_TRUE(o.run);
  EXPECT_EQ(o.event, FaultReactionEvent::Reset);
}

TEST(FaultReaction, AResetWhileTheEstimateIsStillMissingIsReportedThenLatchesAgain) {
  FaultReaction f(sensorless(FaultReactionConfig::OnMissingEstimate::Disable));
  std::uint64_t k = 0;
  FaultReactionOutput o;
  for (; k < 30 && o.event != FaultReactionEvent::EstimateLost; ++k) o = f.step({k, 0, true, 0});
  ASSERT_EQ(o.event, FaultReactionEvent::EstimateLost);
  f.clear();
  // Both events are published, one per step, and the inverter never runs in between.
  o = f.step({k, 0, true, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::Reset);
  EXPECT_FALSE(o.run);
  o = f.step({k + 1, 0, true, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::EstimateLost);
  EXPECT_FALSE(o.run);
  o = f.step({k + 2, 0, true, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::None);
  EXPECT_FALSE(o.run);
}

TEST(FaultReaction, MissingEstimateFallsBackToTheEncoder) {
  FaultReaction f(sensorless(FaultReactionConfig::OnMissingEstimate::Encoder));
  auto o = f.step({100, 0, false, 0});  // a restarted controller: counted from its first step
  EXPECT_TRUE(o.use_estimate);
  EXPECT_EQ(o.event, FaultReactionEvent::None);
  for (std::uint64_t k = 101; k <= 106; ++k) o = f.step({k, 0, false, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::EstimateFallback);
  EXPECT_TRUE(o.run);
  EXPECT_FALSE(o.use_estimate);
  o = f.step({107, 0, true, 106});
  EXPECT_FALSE(o.use_estimate) << "the fallback holds until a fault reset";
}

TEST(FaultReaction, PlantFaultHoldsWhileReportedAndMeasurementLossLatches) {
  FaultReactionConfig c;  // encoder feedback: the estimate is never watched
  FaultReaction f(c);
  EXPECT_TRUE(f.step({0, 0, false, 0}).run);
  EXPECT_TRUE(f.step({5000, 0, false, 0}).run);
  auto o = f.step({5001, 4, false, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::PlantFault);
  EXPECT_FALSE(o.run);
  o = f.step({5002, 0, false, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::PlantFaultCleared);
  EXPECT_TRUE(o.run);
  f.measurement_lost();
  o = f.step({5003, 0, false, 0});
  EXPECT_EQ(o.event, FaultReactionEvent::MeasurementLost);
  EXPECT_FALSE(o.run);
  EXPECT_FALSE(f.step({5004, 0, false, 0}).run);
  f.clear();
  EXPECT_TRUE(f.step({5005, 0, false, 0}).run);
}

TEST(FaultReaction, InvalidConfigIsRefused) {
  FaultReactionConfig c;
  c.estimate_timeout_steps = 0;
  EXPECT_THROW(FaultReaction{c}, std::invalid_argument);
  c.estimate_timeout_steps = 1;
  c.measurement_timeout_steps = 0;
  EXPECT_THROW(FaultReaction{c}, std::invalid_argument);
}

TEST(CommandScreen, EachKindOfGarbageIsRejectedAndCounted) {
  CommandScreen s;
  InverterCommand ok;
  ok.enable = true;
  EXPECT_EQ(s.step(ok, 10, 10), CommandVerdict::Accepted);
  EXPECT_EQ(s.step(ok, 10, 11), CommandVerdict::StaleSeq) << "a repeat of the accepted step";
  EXPECT_EQ(s.step(ok, 3, 11), CommandVerdict::StaleSeq);
  EXPECT_EQ(s.step(ok, 1000000, 11), CommandVerdict::FutureSeq);
  EXPECT_EQ(s.step(ok, 12, 11), CommandVerdict::FutureSeq) << "no controller has measurement 12 yet";
  InverterCommand nan = ok;
  nan.duty[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.step(nan, 11, 11), CommandVerdict::NonFiniteDuty);
  InverterCommand range = ok;
  range.duty[2] = 1.5;
  EXPECT_EQ(s.step(range, 11, 11), CommandVerdict::DutyOutOfRange);
  InverterCommand sw = ok;
  sw.kind = InverterCommand::Kind::Switching;
  sw.switches = {1, 2, 0};
  EXPECT_EQ(s.step(sw, 11, 11), CommandVerdict::InvalidSwitchingState);
  InverterCommand kind = ok;
  kind.kind = static_cast<InverterCommand::Kind>(7);
  EXPECT_EQ(s.step(kind, 11, 11), CommandVerdict::UnknownKind);
  EXPECT_EQ(s.step(nan, 3, 11), CommandVerdict::NonFiniteDuty) << "content is judged before the seq";
  EXPECT_EQ(s.step(ok, 11, 11), CommandVerdict::Accepted) << "rejections do not advance the accepted seq";
  const auto& c = s.counts();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.stale_seq, 2u);
  EXPECT_EQ(c.future_seq, 2u);
  EXPECT_EQ(c.non_finite_duty, 2u);
  EXPECT_EQ(c.duty_out_of_range, 1u);
  EXPECT_EQ(c.invalid_switching_state, 1u);
  EXPECT_EQ(c.unknown_kind, 1u);
  EXPECT_EQ(c.rejected(), 9u);
  EXPECT_TRUE(is_content_fault(CommandVerdict::NonFiniteDuty));
  EXPECT_FALSE(is_content_fault(CommandVerdict::StaleSeq));
}
