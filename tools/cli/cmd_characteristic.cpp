// drivebench characteristic: steady-state torque, current, power factor,
// power and efficiency versus speed from the equivalent circuit, for a motor
// file and a sinusoidal supply. Speeds in rpm at this edge, SI inside.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "drivebench/config/config.hpp"
#include "drivebench/core/characteristic.hpp"
#include "drivebench/core/types.hpp"

namespace {

struct Options {
  std::string motor_file;
  double supply_v = 230.0;
  double supply_hz = 50.0;
  std::string speeds = "0:1500:50";
  bool csv = false;
};

void parse_speeds(const std::string& text, double& from, double& to, double& step) {
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : text.find(':', c1 + 1);
  if (c2 == std::string::npos)
    throw drivebench::cli::CommandFailure(2, "--speeds must be A:B:STEP in rpm (got '" + text + "')");
  try {
    from = std::stod(text.substr(0, c1));
    to = std::stod(text.substr(c1 + 1, c2 - c1 - 1));
    step = std::stod(text.substr(c2 + 1));
  } catch (const std::exception&) {
    throw drivebench::cli::CommandFailure(2, "--speeds must be A:B:STEP with numbers (got '" + text + "')");
  }
}

void run(const Options& o) {
  using namespace drivebench::core;
  const MotorParameters motor = drivebench::config::load_motor(o.motor_file);
  double from = 0.0, to = 0.0, step = 0.0;
  parse_speeds(o.speeds, from, to, step);
  CharacteristicRequest q;
  q.v_rms = o.supply_v;
  q.frequency = o.supply_hz;
  q.speed_from = rpm_to_rad_s(from);
  q.speed_to = rpm_to_rad_s(to);
  q.speed_step = rpm_to_rad_s(step);
  CharacteristicResult r;
  try {
    r = characteristic(motor, q);
  } catch (const std::invalid_argument& e) {
    throw drivebench::cli::CommandFailure(2, e.what());
  }
  if (o.csv) {
    std::printf("speed_rpm,slip,torque_nm,shaft_torque_nm,current_a_rms,power_factor,input_w,copper_w,output_w,efficiency\n");
    for (const auto& p : r.points)
      std::printf("%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", rad_s_to_rpm(p.speed), p.slip, p.torque,
                  p.shaft_torque, p.current_rms, p.power_factor, p.input_power, p.copper_losses, p.output_power,
                  p.efficiency);
    return;
  }
  std::printf("motor %s, supply %g V RMS phase, %g Hz: synchronous %.1f rpm, no-load current %.3f A RMS\n",
              motor.name.c_str(), o.supply_v, o.supply_hz, rad_s_to_rpm(r.synchronous_speed), r.no_load_current);
  std::printf("starting torque %.3f N m; breakdown %.3f N m at %.1f rpm\n", r.starting_torque, r.breakdown_torque,
              rad_s_to_rpm(r.breakdown_speed));
  std::printf("%9s %8s %9s %9s %8s %6s %9s %9s %6s\n", "rpm", "slip", "Te N.m", "shaft", "I A", "pf", "Pin W",
              "Pout W", "eff");
  for (const auto& p : r.points)
    std::printf("%9.1f %8.4f %9.4f %9.4f %8.4f %6.3f %9.2f %9.2f %6.3f\n", rad_s_to_rpm(p.speed), p.slip, p.torque,
                p.shaft_torque, p.current_rms, p.power_factor, p.input_power, p.output_power, p.efficiency);
}

const bool registered = drivebench::cli::register_command(
    {"characteristic", "steady-state torque/current/efficiency vs speed (equivalent circuit)", [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option("--motor", o->motor_file, "motor YAML file")->required();
       app.add_option("--supply-v", o->supply_v, "phase voltage, V RMS")->capture_default_str();
       app.add_option("--supply-hz", o->supply_hz, "supply frequency, Hz")->capture_default_str();
       app.add_option("--speeds", o->speeds, "speed grid A:B:STEP, rpm")->capture_default_str();
       app.add_flag("--csv", o->csv, "CSV output");
       app.callback([o] { run(*o); });
     }});

}  // namespace
