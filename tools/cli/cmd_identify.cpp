// drivebench identify: motor parameters for the controller.
//   --from-measurements FILE.yaml   offline, from hand-measured classical tests
//                                   (core::identify_from_measurements, thesis section 2.3);
//   --config SCENARIO.yaml          live: an automatic identification run
//                                   (core::CommissioningRun) against whatever plant
//                                   publishes on the scenario's drive and domain, through
//                                   the inverter-command, load-command and measurement topics.
// Both print every intermediate result and can write a motor file (--out).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "command.hpp"
#include "commissioning_node.hpp"
#include "drivebench/config/config.hpp"
#include "drivebench/core/commissioning.hpp"
#include "drivebench/core/motor_identification.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string measurements;
  std::string scenario;
  std::string base_motor;  // offline: nameplate values for --out; live: the nameplate (and J, Cf of a standstill run)
  std::string out;
  std::string name;
  int domain = -1;
  bool standstill = false;
  bool launch_plant = false;
  double ready_timeout = 20.0;
};

void write(const std::string& path, const core::MotorParameters& m, const std::vector<std::string>& comment) {
  try {
    config::save_motor(path, m, comment);
  } catch (const config::ConfigError& e) {
    throw CommandFailure(1, e.what());
  }
  std::printf("wrote %s\n", path.c_str());
}

void run_offline(const Options& o) {
  core::IdentificationMeasurements meas = config::load_identification_measurements(o.measurements);
  core::IdentificationResult r;
  try {
    r = core::identify_from_measurements(meas);
  } catch (const core::IdentificationError& e) {
    throw CommandFailure(2, o.measurements + ": " + e.what());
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
    write(o.out, m, {"Identified by `drivebench identify --from-measurements " + o.measurements + "` (thesis section 2.3);",
                     "per phase of the star equivalent."});
  }
}

void print_report(const core::CommissioningRecord& rec, const core::CommissioningResult& r, const core::Nameplate& np) {
  std::printf("DC test             Rs = v_alpha / i_alpha = %.4g V / %.4g A = %.5g ohm\n", rec.dc_voltage, rec.dc_current, r.Rs);
  std::printf("standstill test     %9s %10s %10s %10s %10s %11s\n", "f Hz", "I A rms", "|Z| ohm", "R ohm", "X ohm", "fit resid %");
  std::size_t k = 0;
  for (const auto& p : rec.standstill)
    std::printf("                    %9.3f %10.4f %10.4f %10.4f %10.4f %11.3f\n", p.frequency, p.current, std::abs(p.impedance),
                p.impedance.real(), p.impedance.imag(), 100.0 * r.fit_residuals[k++]);
  if (!rec.no_load.empty()) {
    std::printf("no-load test        %9s %10s %10s %10s %10s %11s %10s %11s\n", "V rms", "I A rms", "P W", "Q VAR", "speed rpm", "slip %",
                "loss res W", "fit resid %");
    for (std::size_t i = 0; i < rec.no_load.size(); ++i) {
      const auto& p = rec.no_load[i];
      std::printf("                    %9.2f %10.4f %10.3f %10.2f %10.2f %11.4f %10.3f %11.3f\n", p.voltage, p.current, p.power,
                  p.reactive_power, core::rad_s_to_rpm(p.speed), 100.0 * p.slip, i < r.loss_residuals.size() ? r.loss_residuals[i] : 0.0,
                  100.0 * r.fit_residuals[k++]);
    }
  }
  std::printf("T-circuit fit       Ls = Lr = %.5g H, M = %.5g H, Rr = %.5g ohm (rms residual %.3f %%)\n", r.Ls, r.M, r.Rr,
              100.0 * r.fit_rms);
  std::printf("blocked rotor       thesis approximation at the highest frequency: Req = %.4g ohm, Req - Rs = %.4g ohm, Leq = %.4g H\n",
              r.Req, r.Req - r.Rs, r.Leq);
  if (r.mechanics_identified) {
    std::printf("loss split          P0 - P_js = a V^2 + Cf w^2/(1-s): a = %.4g W/V^2, Cf = %.5g N m s/rad; P_mec = %.4g W\n",
                r.iron_loss_coefficient, r.Cf, r.mechanical_loss);
    if (rec.no_load.size() >= 2)
      std::printf("                    thesis line P_f = %.4g V^2 + %.4g W (rms residual %.3g W)\n", r.loss_line.slope, r.loss_line.intercept,
                  r.loss_line.rms_residual);
    std::printf("deceleration test   tau = J/Cf = %.4g s (ln-fit rms residual %.2g), J = Cf tau = %.5g kg m^2\n", r.tau,
                r.coast_rms_residual, r.J);
  }
  std::printf("identified motor    %s: Rs %.5g, Rr %.5g, Ls %.5g, Lr %.5g, M %.5g, J %.5g, Cf %.5g (nameplate: %.0f V, %.3g A, %.0f Hz, %d pole pairs)\n",
              r.motor.name.c_str(), r.motor.Rs, r.motor.Rr, r.motor.Ls, r.motor.Lr, r.motor.M, r.motor.J, r.motor.Cf, np.rated_voltage,
              np.rated_current, np.rated_frequency, np.pole_pairs);
  for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());
}

void run_live(const Options& o) {
  config::ScenarioConfig s;
  core::MotorParameters nameplate_motor;
  try {
    s = config::load_scenario(o.scenario);
    nameplate_motor = o.base_motor.empty() ? s.controller_motor : config::load_motor(o.base_motor);
  } catch (const config::ConfigError& e) {
    throw CommandFailure(2, std::string("configuration error: ") + e.what());
  }
  if (o.domain >= 0) {
    s.domain = o.domain;
    setenv("DRIVEBENCH_DOMAIN", std::to_string(o.domain).c_str(), 1);
  }
  // The plant waits for the commissioning component instead of the controller and load generator.
  setenv("DRIVEBENCH_PEERS", "commissioning", 0);
  const std::string peers = std::getenv("DRIVEBENCH_PEERS");

  core::CommissioningConfig cc = s.commissioning;
  cc.nameplate = core::Nameplate::of(nameplate_motor);
  if (o.standstill) cc.standstill = true;
  const auto problems = core::validate(cc);
  if (!problems.empty()) throw CommandFailure(2, "configuration error: " + s.file + ": commissioning." + problems.front());
  double planned = 0.0;
  try {
    planned = core::CommissioningRun(cc, s.control_period).planned_duration();
  } catch (const std::invalid_argument& e) {
    throw CommandFailure(2, "configuration error: " + s.file + ": " + e.what());
  }
  std::printf("identify: %s run on drive '%s', domain %d, control period %g s, up to %.1f s of plant time (%s)\n",
              cc.standstill ? "standstill" : "rotating", s.drive.c_str(), s.domain, s.control_period, planned,
              s.mode == config::TimingMode::Lockstep ? "lockstep" : "real time");
  if (s.duration < planned)
    std::printf("identify: warning: the scenario lasts %.1f s; the plant may finish before the run does\n", s.duration);
  std::fflush(stdout);

  std::vector<Child> plant;
  if (o.launch_plant) {
    const fs::path exe = bin_dir() / "drivebench-plant";
    if (!fs::exists(exe)) throw CommandFailure(1, "component binary not found: " + exe.string());
    const std::string log = o.out.empty() ? "identify-plant.log" : (fs::absolute(o.out).parent_path() / "identify-plant.log").string();
    std::vector<std::string> env{"DRIVEBENCH_PEERS=" + peers};
    if (o.domain >= 0) env.push_back("DRIVEBENCH_DOMAIN=" + std::to_string(o.domain));
    Child c{"plant", -1, 0, false, log};
    c.pid = spawn({exe.string(), "--config", s.file}, log, env);
    plant.push_back(c);
  }

  dds::NodeArgs args;
  args.ready_timeout = o.ready_timeout;
  dds::install_stop_handlers();
  nodes::CommissioningOutcome outcome;
  try {
    outcome = nodes::run_commissioning(s, cc, args);
  } catch (...) {
    stop_all(plant);
    throw;
  }
  if (!plant.empty()) {
    for (int i = 0; i < 1500 && !plant[0].exited; ++i) {
      reap(plant, false);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    stop_all(plant);
    if (failed(plant[0]))
      std::fprintf(stderr, "identify: the plant failed (%s); last lines of %s:\n%s", describe(plant[0]).c_str(), plant[0].log.c_str(),
                   tail(plant[0].log, 8).c_str());
  }
  if (outcome.exit_code == dds::kExitTimeout)
    throw CommandFailure(4, "no plant answered on drive '" + s.drive + "', domain " + std::to_string(s.domain) +
                                " (start it with DRIVEBENCH_PEERS=" + peers + ", or use --launch-plant)");
  if (outcome.stage == core::CommissioningStage::Aborted)
    throw CommandFailure(5, "identification aborted, inverter disabled: " + outcome.abort_reason);
  if (outcome.exit_code != dds::kExitOk) throw CommandFailure(1, "identification incomplete: " + outcome.abort_reason);

  core::CommissioningResult r;
  try {
    r = core::evaluate_commissioning(outcome.record, cc.nameplate, nameplate_motor);
  } catch (const core::IdentificationError& e) {
    throw CommandFailure(1, std::string("identification failed: ") + e.what());
  }
  r.motor.name = o.name.empty() ? nameplate_motor.name + "-identified" : o.name;
  std::printf("identify: %llu steps\n", static_cast<unsigned long long>(outcome.steps));
  print_report(outcome.record, r, cc.nameplate);
  if (!o.out.empty()) {
    char fit[160];
    std::snprintf(fit, sizeof fit, "T-circuit fit rms residual %.3f %% over %zu impedance points%s", 100.0 * r.fit_rms,
                  r.fit_residuals.size(), r.mechanics_identified ? "" : "; J and Cf copied from the nameplate motor (standstill run)");
    write(o.out, r.motor, {"Identified by `drivebench identify --config " + s.file + "` (automatic " + (cc.standstill ? "standstill" : "rotating") +
                               " identification run on drive " + s.drive + ");",
                           fit, "per phase of the star equivalent, Lr = Ls assumed."});
  }
}

const bool registered = register_command(
    {"identify", "motor parameters: offline from the classical tests, or an automatic identification run against a plant", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       auto* offline = app.add_option("--from-measurements", opts->measurements, "measurements YAML (config/identification/)")->check(CLI::ExistingFile);
       auto* live = app.add_option("--config", opts->scenario, "scenario YAML naming the plant's drive, domain, QoS, period and the commissioning: section")
                        ->check(CLI::ExistingFile);
       offline->excludes(live);
       app.add_option("--motor", opts->base_motor,
                      "offline: motor YAML whose nameplate values the output keeps; live: the nameplate (default: the scenario's controller motor)");
       app.add_option("--out", opts->out, "write the identified motor YAML here");
       app.add_option("--name", opts->name, "name of the identified motor");
       app.add_option("--plant-domain", opts->domain, "live: DDS domain of the plant (overrides the scenario)");
       app.add_flag("--standstill", opts->standstill, "live: standstill run only (no rotation; J and Cf not identified)");
       app.add_flag("--launch-plant", opts->launch_plant, "live: start drivebench-plant with the scenario (the emulator) for the run");
       app.add_option("--ready-timeout", opts->ready_timeout, "live: s to wait for the plant");
       app.callback([opts] {
         if (!opts->measurements.empty()) return run_offline(*opts);
         if (!opts->scenario.empty()) return run_live(*opts);
         throw CommandFailure(2, "identify: give --from-measurements FILE or --config SCENARIO");
       });
     }});

}  // namespace
}  // namespace drivebench::cli
