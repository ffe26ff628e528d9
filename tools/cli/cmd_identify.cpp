// drivebench identify --from-measurements FILE.yaml [--motor BASE.yaml] [--out motor.yaml]
// Offline motor identification from the classical tests of thesis section 2.3
// (drivebench::core::identify_from_measurements); prints every intermediate
// result and optionally writes a motor file in the config/motors format.
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "command.hpp"
#include "drivebench/config/config.hpp"
#include "drivebench/core/motor_identification.hpp"
#include "drivebench/core/types.hpp"

namespace {

struct Options {
  std::string measurements;
  std::string base_motor;  // nameplate values for --out (default: thesis Table A.1)
  std::string out;
  std::string name;
};

void write_motor(const std::string& path, const drivebench::core::MotorParameters& m) {
  std::ofstream f(path);
  if (!f) throw drivebench::cli::CommandFailure(1, "cannot write '" + path + "'");
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "# Identified by `drivebench identify` (thesis section 2.3); per phase of the star equivalent.\n"
                "motor:\n"
                "  name: %s\n"
                "  rated_power_w: %.10g\n  rated_voltage_v: %.10g\n  rated_current_a: %.10g\n"
                "  rated_speed_rpm: %.10g\n  rated_frequency_hz: %.10g\n  pole_pairs: %d\n"
                "  Rs: %.6g                    # ohm\n  Rr: %.6g                   # ohm\n"
                "  Ls: %.6g                    # H\n  Lr: %.6g                    # H\n  M: %.6g                     # H\n"
                "  J: %.6g                   # kg m^2\n  Cf: %.6g                  # N m s/rad\n",
                m.name.c_str(), m.rated_power, m.rated_voltage, m.rated_current,
                drivebench::core::rad_s_to_rpm(m.rated_speed), m.rated_frequency, m.pole_pairs, m.Rs, m.Rr, m.Ls,
                m.Lr, m.M, m.J, m.Cf);
  f << buf;
  if (!f) throw drivebench::cli::CommandFailure(1, "error writing '" + path + "'");
}

void run(const Options& o) {
  using namespace drivebench;
  core::IdentificationMeasurements meas = config::load_identification_measurements(o.measurements);
  core::IdentificationResult r;
  try {
    r = core::identify_from_measurements(meas);
  } catch (const core::IdentificationError& e) {
    throw cli::CommandFailure(2, o.measurements + ": " + e.what());
  }
  std::printf("two-phase DC test   Rs  = E/(2I)              = %.4g ohm\n", r.Rs);
  std::printf("no-load test        Ls  = 3U^2/(Q0 w)         = %.4g H%s\n", r.Ls_no_load,
              meas.stator_inductance_measured ? " (measured Ls used instead)" : "");
  std::printf("                    Ls used = %.4g H, Lr = Ls\n", r.Ls);
  std::printf("blocked rotor       Req = Pcc/Icc^2           = %.4g ohm\n", r.Req);
  std::printf("                    Rr  = Req - Rs            = %.4g ohm\n", r.Rr);
  std::printf("                    Leq = Qcc/(3w(Icc/V3)^2)  = %.4g H\n", r.Leq);
  std::printf("                    M   = sqrt(Ls^2 - Leq Ls) = %.4g H (k = %.3f)\n", r.M, r.coupling);
  if (!r.no_load_iron_mech_losses.empty()) {
    std::printf("no-load sweep       %10s %10s %10s %10s\n", "V0^2", "P_js W", "P_f W", "residual W");
    for (std::size_t i = 0; i < r.no_load_iron_mech_losses.size(); ++i)
      std::printf("                    %10.6g %10.4g %10.4g %10.3g\n", r.no_load_voltage_squared[i],
                  r.no_load_stator_joule_losses[i], r.no_load_iron_mech_losses[i],
                  i < r.loss_fit.residuals.size() ? r.loss_fit.residuals[i] : 0.0);
    std::printf("                    fit P_f = %.5g V0^2 + %.4g W (rms residual %.3g W, R^2 %.4f)\n",
                r.loss_fit.slope, r.loss_fit.intercept, r.loss_fit.rms_residual, r.loss_fit.r_squared);
  }
  std::printf("mechanical loss     P_mec = %.4g W (%s)\n", r.mechanical_loss,
              r.mechanical_loss_from_fit ? "fit intercept" : "user supplied");
  std::printf("deceleration test   J  = P_mec/(w dw/dt)      = %.4g kg m^2\n", r.J);
  std::printf("                    Cf = J/dt                 = %.4g N m s/rad\n", r.Cf);
  for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());

  if (!o.out.empty()) {
    core::MotorParameters base = o.base_motor.empty() ? core::MotorParameters{} : config::load_motor(o.base_motor);
    auto m = r.apply_to(base);
    if (!o.name.empty()) m.name = o.name;
    else if (!meas.name.empty()) m.name = meas.name;
    write_motor(o.out, m);
    std::printf("wrote %s\n", o.out.c_str());
  }
}

const bool registered = drivebench::cli::register_command(
    {"identify", "motor parameters from the classical tests (thesis section 2.3)", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("--from-measurements", opts->measurements, "measurements YAML (config/identification/)")
           ->required()
           ->check(CLI::ExistingFile);
       app.add_option("--motor", opts->base_motor, "motor YAML whose nameplate values the output keeps");
       app.add_option("--out", opts->out, "write the identified motor YAML here");
       app.add_option("--name", opts->name, "name of the identified motor (default: the file's identification.name, else the base motor's)");
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
