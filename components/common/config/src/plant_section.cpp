#include "drivebench/config/config.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::config {

core::PlantConfig parse_plant(const Node& n, const core::MotorParameters& motor) {
  core::PlantConfig c;
  c.motor = motor;
  c.substeps = n.integer("substeps", c.substeps, 1, 1000);
  if (auto inv = n.optional_child("inverter")) {
    const auto model = inv->choice("model", "averaged", {"averaged", "switching", "carrier_pwm"});
    c.inverter.model = model == "averaged"    ? core::InverterConfig::Model::Averaged
                       : model == "switching" ? core::InverterConfig::Model::Switching
                                              : core::InverterConfig::Model::CarrierPwm;
    c.inverter.vdc = inv->number("vdc", c.inverter.vdc, Range::positive());
    c.inverter.carrier_frequency = inv->number("carrier_frequency_hz", c.inverter.carrier_frequency, Range::positive());
    c.inverter.dead_time = inv->number("dead_time", c.inverter.dead_time, Range::between(0.0, 1e-4));
    c.inverter.device_drop = inv->number("device_drop_v", c.inverter.device_drop, Range::between(0.0, 10.0));
    inv->finish();
  }
  if (auto enc = n.optional_child("encoder")) {
    c.encoder.pulses_per_rev = enc->integer("pulses_per_rev", c.encoder.pulses_per_rev, 1, 1 << 20);
    c.encoder.speed_window = enc->number("speed_window", c.encoder.speed_window, Range::positive());
    enc->finish();
  }
  if (auto load = n.optional_child("load")) {
    const auto model = load->choice("model", "powder_brake", {"powder_brake", "ideal"});
    c.load.kind = model == "ideal" ? core::LoadModelConfig::Kind::Ideal : core::LoadModelConfig::Kind::PowderBrake;
    c.load.max_torque = load->number("max_torque", c.load.max_torque, Range::positive());
    c.load.time_constant = load->number("time_constant", c.load.time_constant, Range::non_negative());
    load->finish();
  }
  if (auto prot = n.optional_child("protection")) {
    c.protection.max_current = prot->number("max_current", c.protection.max_current, Range::positive());
    c.protection.max_speed = core::rpm_to_rad_s(prot->number("max_speed_rpm", core::rad_s_to_rpm(c.protection.max_speed), Range::positive()));
    prot->finish();
  }
  n.finish();
  return c;
}

}  // namespace drivebench::config
