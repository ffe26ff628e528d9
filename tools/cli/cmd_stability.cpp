// drivebench stability: closed-loop poles of the V/f speed loop (thesis
// section 3.5, eq. 3.13) and the largest stable ki over a kp range.
// Text output only (no PNG: plots belong to the analysis scripts).
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "drivebench/core/speed_loop_stability.hpp"

namespace {

struct Options {
  std::string kp_range = "0.001:10";
  std::string ki_range = "0.000001:1";
  double gamma = 50.0;
  double J = 0.0023;
  double Cf = 0.0008;
  double kp_value = 0.0024;
  double ki_value = 0.0001;
  int points = 21;
};

void parse_range(const std::string& text, double& lo, double& hi) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw drivebench::cli::CommandFailure(2, "range must be A:B (got '" + text + "')");
  try {
    lo = std::stod(text.substr(0, colon));
    hi = std::stod(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw drivebench::cli::CommandFailure(2, "range must be A:B with numbers (got '" + text + "')");
  }
}

void run(const Options& o) {
  drivebench::core::StabilityQuery q;
  q.model = {o.J, o.Cf, o.gamma};
  parse_range(o.kp_range, q.kp_min, q.kp_max);
  parse_range(o.ki_range, q.ki_min, q.ki_max);
  q.kp_value = o.kp_value;
  q.ki_value = o.ki_value;
  q.points = o.points;
  drivebench::core::StabilityReport r;
  try {
    r = drivebench::core::analyse_speed_loop(q);
  } catch (const std::invalid_argument& e) {
    throw drivebench::cli::CommandFailure(2, e.what());
  }
  std::printf("char. polynomial: J s^3 + (J G + Cf) s^2 + G (Cf + kp) s + G ki; J=%g Cf=%g G=%g\n", o.J, o.Cf, o.gamma);
  std::printf("poles at kp=%g ki=%g:", q.kp_value, q.ki_value);
  for (const auto& p : r.poles) std::printf("  %.6g%+.6gj", p.real(), p.imag());
  std::printf("\n%s; largest stable ki: %.6g (Routh), %.6g (bisection)\n", r.stable ? "stable" : "UNSTABLE",
              r.ki_max_routh, r.ki_max_bisection);
  std::printf("ki=%g over kp in [%g, %g]: %s\n", q.ki_value, q.kp_min, q.kp_max,
              r.stable_over_kp_range ? "stable everywhere" : "unstable somewhere");
  std::printf("%14s %16s %16s %16s\n", "kp", "ki_max_routh", "ki_max_bisect", "maxRe(ki_value)");
  for (std::size_t k = 0; k < r.boundary.size(); ++k)
    std::printf("%14.6g %16.6g %16.6g %16.6g\n", r.boundary[k].kp, r.boundary[k].ki_max_routh,
                r.boundary[k].ki_max_bisection, r.kp_sweep[k].max_real_pole);
  std::printf("%14s %16s (kp=%g)\n", "ki", "maxRe(pole)", q.kp_value);
  for (const auto& pt : r.ki_sweep) std::printf("%14.6g %16.6g %s\n", pt.ki, pt.max_real_pole, pt.stable ? "" : "unstable");
}

const bool registered = drivebench::cli::register_command(
    {"stability", "closed-loop poles of the V/f speed loop (thesis eq. 3.13)", [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option("--kp", o->kp_range, "kp sweep range A:B (log-spaced)")->capture_default_str();
       app.add_option("--ki", o->ki_range, "ki sweep range A:B (log-spaced)")->capture_default_str();
       app.add_option("--gamma", o->gamma, "speed-feedback filter pole Gamma, 1/s")->capture_default_str();
       app.add_option("--J", o->J, "inertia, kg m^2")->capture_default_str();
       app.add_option("--Cf", o->Cf, "viscous friction, N m s/rad")->capture_default_str();
       app.add_option("--kp-value", o->kp_value, "kp of the operating point")->capture_default_str();
       app.add_option("--ki-value", o->ki_value, "ki of the operating point")->capture_default_str();
       app.add_option("--points", o->points, "samples per sweep")->capture_default_str();
       app.callback([o] { run(*o); });
     }});

}  // namespace
