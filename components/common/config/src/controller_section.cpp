#include "drivebench/config/config.hpp"

namespace drivebench::config {

core::ControllerConfig parse_controller(const Node& n, Feedback& feedback) {
  core::ControllerConfig c;
  const auto type = n.choice("type", "vf", {"vf", "dtc", "foc"});
  c.kind = type == "vf" ? core::ControllerConfig::Kind::Vf : type == "dtc" ? core::ControllerConfig::Kind::Dtc : core::ControllerConfig::Kind::Foc;
  feedback = n.choice("feedback", "encoder", {"encoder", "estimator"}) == "encoder" ? Feedback::Encoder : Feedback::Estimator;
  c.max_current = n.number("max_current", c.max_current, Range::positive());
  if (auto vf = n.optional_child("vf")) {
    c.vf.kp = vf->number("kp", c.vf.kp, Range::non_negative());
    c.vf.ki = vf->number("ki", c.vf.ki, Range::non_negative());
    c.vf.max_slip_pulsation = vf->number("max_slip_pulsation", c.vf.max_slip_pulsation, Range::non_negative());
    c.vf.boost_voltage = vf->number("boost_voltage", c.vf.boost_voltage, Range::non_negative());
    c.vf.max_voltage = vf->number("max_voltage", c.vf.max_voltage, Range::non_negative());
    c.vf.space_vector = vf->boolean("space_vector", c.vf.space_vector);
    vf->finish();
  }
  return c;  // the caller finishes `n` (it also holds `motor`)
}

}  // namespace drivebench::config
