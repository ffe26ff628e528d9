#include "drivebench/config/config.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::config {

core::MotorParameters parse_motor(const Node& n) {
  core::MotorParameters p;
  p.name = n.string("name", p.name);
  const Range pos = Range::positive();
  p.rated_power = n.number("rated_power_w", p.rated_power, pos);
  p.rated_voltage = n.number("rated_voltage_v", p.rated_voltage, pos);
  p.rated_current = n.number("rated_current_a", p.rated_current, pos);
  p.rated_speed = core::rpm_to_rad_s(n.number("rated_speed_rpm", core::rad_s_to_rpm(p.rated_speed), pos));
  p.rated_frequency = n.number("rated_frequency_hz", p.rated_frequency, pos);
  p.pole_pairs = n.integer("pole_pairs", p.pole_pairs, 1, 64);
  p.Rs = n.required_number("Rs", pos);
  p.Rr = n.required_number("Rr", pos);
  p.Ls = n.required_number("Ls", pos);
  p.Lr = n.required_number("Lr", pos);
  p.M = n.required_number("M", pos);
  p.J = n.required_number("J", pos);
  p.Cf = n.number("Cf", p.Cf, Range::non_negative());
  n.finish();
  const auto errors = core::validate(p);
  if (!errors.empty()) n.fail("", errors.front());
  return p;
}

core::MotorParameters load_motor(const std::string& path) {
  const Node root = Node::load_file(path);
  return parse_motor(root.child("motor"));
}

}  // namespace drivebench::config
