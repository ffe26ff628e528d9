#include "drivebench/config/config.hpp"

namespace drivebench::config {

core::IdentificationMeasurements parse_identification(const Node& n) {
  core::IdentificationMeasurements m;
  const Range pos = Range::positive();
  m.name = n.string("name", "");
  {
    const Node dc = n.child("dc_test");
    m.dc_voltage = dc.required_number("voltage_v", pos);
    m.dc_current = dc.required_number("current_a", pos);
    dc.finish();
  }
  {
    const Node nl = n.child("no_load_test");
    m.no_load_voltage = nl.required_number("voltage_v", pos);
    m.no_load_reactive_power = nl.required_number("reactive_power_var", pos);
    m.frequency = nl.number("frequency_hz", m.frequency, pos);
    if (nl.has("stator_inductance_measured_h")) m.stator_inductance_measured = nl.required_number("stator_inductance_measured_h", pos);
    nl.finish();
  }
  if (n.has("no_load_sweep")) {
    const YAML::Node sweep = n.yaml()["no_load_sweep"];
    if (!sweep.IsSequence()) n.fail("no_load_sweep", "must be a list of {voltage_v, current_a, power_w}");
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      const Node p(sweep[i], n.file(), n.key_path("no_load_sweep[" + std::to_string(i) + "]"));
      if (!sweep[i].IsMap()) p.fail("", "must be a mapping {voltage_v, current_a, power_w}");
      core::NoLoadPoint pt;
      pt.voltage = p.required_number("voltage_v", pos);
      pt.current = p.required_number("current_a", Range::non_negative());
      pt.power = p.required_number("power_w", Range::non_negative());
      p.finish();
      m.no_load_sweep.push_back(pt);
    }
  }
  if (n.has("mechanical_loss_w")) m.mechanical_loss = n.required_number("mechanical_loss_w", Range::non_negative());
  {
    const Node br = n.child("blocked_rotor_test");
    m.blocked_voltage = br.number("voltage_v", 0.0, Range::non_negative());
    m.blocked_current = br.required_number("current_a", pos);
    m.blocked_power = br.required_number("power_w", pos);
    m.blocked_reactive_power = br.required_number("reactive_power_var", pos);
    br.finish();
  }
  {
    const Node de = n.child("deceleration_test");
    m.deceleration_speed = de.required_number("speed_rad_s", pos);
    m.deceleration_slope = de.required_number("slope_rad_s2", pos);
    m.deceleration_interval = de.required_number("interval_s", pos);
    de.finish();
  }
  n.finish();
  return m;
}

core::IdentificationMeasurements load_identification_measurements(const std::string& path) {
  const Node root = Node::load_file(path);
  auto m = parse_identification(root.child("identification"));
  root.finish();
  return m;
}

}  // namespace drivebench::config
