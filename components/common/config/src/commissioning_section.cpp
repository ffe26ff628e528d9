#include <fstream>

#include "drivebench/config/config.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::config {

core::CommissioningConfig parse_commissioning(const Node& n) {
  core::CommissioningConfig c;
  const Range pos = Range::positive(), nn = Range::non_negative();
  c.standstill = n.boolean("standstill", c.standstill);
  c.dc_current = n.number("dc_current", c.dc_current, nn);
  c.dc_time = n.number("dc_time", c.dc_time, pos);
  c.rest_time = n.number("rest_time", c.rest_time, nn);
  c.injection_frequencies = n.number_list("injection_frequencies", c.injection_frequencies, Range::between(0.1, 1000.0));
  c.injection_current = n.number("injection_current", c.injection_current, nn);
  c.injection_periods = n.integer("injection_periods", c.injection_periods, 1, 1000);
  c.brake_torque = n.number("brake_torque", c.brake_torque, nn);
  c.ramp_time = n.number("ramp_time", c.ramp_time, pos);
  c.no_load_voltages = n.number_list("no_load_voltages", c.no_load_voltages, {0.0, 1.1, true, false});
  c.settle_time = n.number("settle_time", c.settle_time, pos);
  c.no_load_periods = n.integer("no_load_periods", c.no_load_periods, 1, 10000);
  c.coast_end_fraction = n.number("coast_end_fraction", c.coast_end_fraction, {0.0, 1.0, true, true});
  c.coast_max_time = n.number("coast_max_time", c.coast_max_time, pos);
  if (auto l = n.optional_child("limits")) {
    c.limits.max_current = l->number("max_current", c.limits.max_current, nn);
    c.limits.max_voltage = l->number("max_voltage", c.limits.max_voltage, nn);
    c.limits.max_speed = core::rpm_to_rad_s(l->number("max_speed_rpm", core::rad_s_to_rpm(c.limits.max_speed), nn));
    c.limits.standstill_speed =
        core::rpm_to_rad_s(l->number("standstill_speed_rpm", core::rad_s_to_rpm(c.limits.standstill_speed), Range::positive()));
    l->finish();
  }
  n.finish();
  return c;
}

void save_motor(const std::string& path, const core::MotorParameters& m, const std::vector<std::string>& comment) {
  std::ofstream f(path);
  if (!f) throw ConfigError(path + ": cannot open for writing");
  for (const auto& line : comment) f << "# " << line << "\n";
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "motor:\n"
                "  name: %s\n"
                "  rated_power_w: %.10g\n  rated_voltage_v: %.10g\n  rated_current_a: %.10g\n"
                "  rated_speed_rpm: %.10g\n  rated_frequency_hz: %.10g\n  pole_pairs: %d\n"
                "  Rs: %.6g    # ohm\n  Rr: %.6g    # ohm, referred to the stator\n"
                "  Ls: %.6g    # H\n  Lr: %.6g    # H\n  M: %.6g     # H\n"
                "  J: %.6g     # kg m^2\n  Cf: %.6g    # N m s/rad\n",
                m.name.c_str(), m.rated_power, m.rated_voltage, m.rated_current, core::rad_s_to_rpm(m.rated_speed),
                m.rated_frequency, m.pole_pairs, m.Rs, m.Rr, m.Ls, m.Lr, m.M, m.J, m.Cf);
  f << buf;
  f.close();
  if (!f) throw ConfigError(path + ": error while writing");
}

}  // namespace drivebench::config
