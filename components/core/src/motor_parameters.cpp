#include "drivebench/core/motor_parameters.hpp"

#include <cmath>
#include <sstream>

namespace drivebench::core {

double MotorParameters::rated_flux() const {
  // Peak phase voltage over the rated electrical pulsation; amplitude-invariant
  // alpha-beta magnitude equals the phase peak.
  return std::sqrt(2.0) * rated_voltage / (2.0 * 3.14159265358979323846 * rated_frequency);
}

std::vector<std::string> validate(const MotorParameters& p) {
  std::vector<std::string> errors;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << name << " must be a finite value > 0 (got " << v << ")";
      errors.push_back(os.str());
    }
  };
  positive("Rs", p.Rs);
  positive("Rr", p.Rr);
  positive("Ls", p.Ls);
  positive("Lr", p.Lr);
  positive("M", p.M);
  positive("J", p.J);
  positive("rated_voltage", p.rated_voltage);
  positive("rated_current", p.rated_current);
  positive("rated_frequency", p.rated_frequency);
  positive("rated_speed", p.rated_speed);
  positive("rated_power", p.rated_power);
  if (!(p.Cf >= 0.0) || !std::isfinite(p.Cf)) {
    std::ostringstream os;
    os << "Cf must be a finite value >= 0 (got " << p.Cf << ")";
    errors.push_back(os.str());
  }
  if (p.pole_pairs < 1) errors.push_back("pole_pairs must be >= 1 (got " + std::to_string(p.pole_pairs) + ")");
  if (p.M > 0 && p.Ls > 0 && p.Lr > 0 && !(p.M * p.M < p.Ls * p.Lr)) {
    std::ostringstream os;
    os << "M^2 must be < Ls*Lr (got M^2 = " << p.M * p.M << ", Ls*Lr = " << p.Ls * p.Lr << ")";
    errors.push_back(os.str());
  }
  return errors;
}

}  // namespace drivebench::core
