#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivebench/core/drive_controller.hpp"

using namespace drivebench::core;

namespace {
double value_of(const DriveController& c, const std::string& name) {
  for (const auto& [n, v] : c.parameters())
    if (n == name) return v;
  ADD_FAILURE() << name << " not listed";
  return std::nan("");
}
}  // namespace

TEST(ControllerParameters, VfGainChangeIsAppliedAndReported) {
  auto c = make_drive_controller(ControllerConfig{}, MotorParameters{});
  const auto r = c->set_parameter("kp", 2.5);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_DOUBLE_EQ(r.value, 2.5);
  EXPECT_DOUBLE_EQ(value_of(*c, "kp"), 2.5);
  // The new gain acts: with zero integral, the slip command is kp * error (until the slip limit).
  ControllerInput in;
  in.speed_reference = 1.0;
  in.speed_feedback = 0.0;
  const auto out = c->step(in, 1e-4);
  EXPECT_NEAR(out.slip_pulsation, 2.5, 1e-9);
}

TEST(ControllerParameters, OutOfRangeAndUnknownAreRefusedWithAReason) {
  for (auto kind : {ControllerConfig::Kind::Vf, ControllerConfig::Kind::Dtc, ControllerConfig::Kind::Foc}) {
    ControllerConfig cfg;
    cfg.kind = kind;
    auto c = make_drive_controller(cfg, MotorParameters{});
    const std::string gain = kind == ControllerConfig::Kind::Vf ? "kp" : "speed_kp";
    const double before = value_of(*c, gain);
    auto r = c->set_parameter(gain, -1.0);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find(gain), std::string::npos) << r.reason;
    EXPECT_DOUBLE_EQ(r.value, before) << "a refused change leaves the value";
    r = c->set_parameter(gain, std::numeric_limits<double>::quiet_NaN());
    EXPECT_FALSE(r.accepted);
    r = c->set_parameter("no_such_gain", 1.0);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find("unknown parameter"), std::string::npos) << r.reason;
    EXPECT_NE(r.reason.find(gain), std::string::npos) << "lists the tunables: " << r.reason;
  }
}

TEST(ControllerParameters, DtcBandsMustBePositive) {
  ControllerConfig cfg;
  cfg.kind = ControllerConfig::Kind::Dtc;
  auto c = make_drive_controller(cfg, MotorParameters{});
  EXPECT_FALSE(c->set_parameter("torque_band", 0.0).accepted);
  const auto r = c->set_parameter("torque_band", 0.5);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_DOUBLE_EQ(value_of(*c, "torque_band"), 0.5);
}
