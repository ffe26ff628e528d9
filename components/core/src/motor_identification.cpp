#include "drivebench/core/motor_identification.hpp"

#include <cmath>
#include <sstream>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

IdentificationError::IdentificationError(std::string f, const std::string& reason)
    : std::invalid_argument(f + ": " + reason), field(std::move(f)) {}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in length");
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) throw std::invalid_argument("fit_line: needs at least two points");
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  // Centred sums: better conditioned than the raw normal equations for V0^2 ~ 1e4.
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("fit_line: all x are equal");
  LineFit f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (f.slope * x[i] + f.intercept);
    f.residuals.push_back(r);
    ss_res += r * r;
  }
  f.rms_residual = std::sqrt(ss_res / n);
  f.r_squared = syy > 0.0 ? 1.0 - ss_res / syy : 1.0;
  return f;
}

MotorParameters IdentificationResult::apply_to(MotorParameters base) const {
  base.Rs = Rs;
  base.Rr = Rr;
  base.Ls = Ls;
  base.Lr = Lr;
  base.M = M;
  base.J = J;
  base.Cf = Cf;
  return base;
}

namespace {
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
void require_positive(const char* field, double v) {
  if (!std::isfinite(v)) throw IdentificationError(field, "must be a finite number (got " + num(v) + ")");
  if (!(v > 0.0)) throw IdentificationError(field, "must be > 0 (got " + num(v) + ")");
}
}  // namespace

IdentificationResult identify_from_measurements(const IdentificationMeasurements& m) {
  IdentificationResult r;

  // --- two-phase DC test: two star phases in series carry I, so E = 2 Rs I.
  require_positive("dc_voltage", m.dc_voltage);
  require_positive("dc_current", m.dc_current);
  r.Rs = m.dc_voltage / (2.0 * m.dc_current);

  // --- no-load test: nearly all of Q0 magnetises Ls, Q0 = 3 U^2 / (omega Ls) per-phase U.
  require_positive("frequency", m.frequency);
  require_positive("no_load_voltage", m.no_load_voltage);
  require_positive("no_load_reactive_power", m.no_load_reactive_power);
  const double omega = kTwoPi * m.frequency;
  r.Ls_no_load = 3.0 * m.no_load_voltage * m.no_load_voltage / (m.no_load_reactive_power * omega);
  if (m.stator_inductance_measured) {
    require_positive("stator_inductance_measured", *m.stator_inductance_measured);
    r.Ls = *m.stator_inductance_measured;
    const double rel = std::abs(r.Ls_no_load - r.Ls) / r.Ls;
    if (rel > 0.05)
      r.notes.push_back("no-load Ls " + num(r.Ls_no_load) + " H differs by " + num(100.0 * rel) +
                        " % from the measured Ls " + num(r.Ls) + " H; the measured value is used");
  } else {
    r.Ls = r.Ls_no_load;
  }
  r.Lr = r.Ls;  // thesis assumption Ls = Lr (equal leakages)

  // --- blocked-rotor test.
  require_positive("blocked_current", m.blocked_current);
  require_positive("blocked_power", m.blocked_power);
  require_positive("blocked_reactive_power", m.blocked_reactive_power);
  if (!(m.blocked_voltage >= 0.0) || !std::isfinite(m.blocked_voltage))
    throw IdentificationError("blocked_voltage", "must be a finite number >= 0 (got " + num(m.blocked_voltage) + ")");
  r.Req = m.blocked_power / (m.blocked_current * m.blocked_current);
  r.Rr = r.Req - r.Rs;
  if (!(r.Rr > 0.0))
    throw IdentificationError("blocked_power", "gives Req = " + num(r.Req) + " ohm <= Rs = " + num(r.Rs) +
                                                   " ohm, i.e. a non-positive rotor resistance");
  const double i_phase = m.blocked_current / kSqrt3;
  r.Leq = m.blocked_reactive_power / (3.0 * omega * i_phase * i_phase);
  // M^2 = Ls^2 - Leq Ls must be > 0 (Leq < Ls); with Lr = Ls this is exactly M^2 < Ls Lr.
  const double m_sq = r.Ls * r.Ls - r.Leq * r.Ls;
  if (!(m_sq > 0.0))
    throw IdentificationError("blocked_reactive_power", "gives Leq = " + num(r.Leq) + " H >= Ls = " + num(r.Ls) +
                                                            " H, so M^2 = Ls^2 - Leq Ls <= 0");
  r.M = std::sqrt(m_sq);
  if (!(r.M * r.M < r.Ls * r.Lr))
    throw IdentificationError("blocked_reactive_power", "M^2 >= Ls Lr (not a physical coupling)");
  r.coupling = r.M / std::sqrt(r.Ls * r.Lr);

  // --- no-load sweep: P_f = P0 - Rs I0^2 (iron + mechanical) against V0^2; intercept = P_mec.
  for (std::size_t i = 0; i < m.no_load_sweep.size(); ++i) {
    const auto& p = m.no_load_sweep[i];
    const std::string f = "no_load_sweep[" + std::to_string(i) + "]";
    if (!(p.voltage > 0.0) || !std::isfinite(p.voltage)) throw IdentificationError(f + ".voltage", "must be > 0");
    if (!(p.current >= 0.0) || !std::isfinite(p.current)) throw IdentificationError(f + ".current", "must be >= 0");
    if (!(p.power >= 0.0) || !std::isfinite(p.power))
      throw IdentificationError(f + ".power", "must be >= 0 (got " + num(p.power) + ")");
    const double pjs = r.Rs * p.current * p.current;
    if (pjs > p.power)
      throw IdentificationError(f + ".power", "P0 = " + num(p.power) + " W is below the stator Joule loss Rs I0^2 = " +
                                                  num(pjs) + " W");
    r.no_load_stator_joule_losses.push_back(pjs);
    r.no_load_iron_mech_losses.push_back(p.power - pjs);
    r.no_load_voltage_squared.push_back(p.voltage * p.voltage);
  }
  const bool can_fit = m.no_load_sweep.size() >= 2;
  if (can_fit) {
    try {
      r.loss_fit = fit_line(r.no_load_voltage_squared, r.no_load_iron_mech_losses);
    } catch (const std::invalid_argument& e) {
      throw IdentificationError("no_load_sweep", e.what());
    }
  }
  if (m.mechanical_loss) {
    require_positive("mechanical_loss", *m.mechanical_loss);
    r.mechanical_loss = *m.mechanical_loss;
    if (can_fit && std::abs(r.loss_fit.intercept - r.mechanical_loss) > 0.2 * r.mechanical_loss)
      r.notes.push_back("user mechanical_loss " + num(r.mechanical_loss) + " W differs from the fit's intercept " +
                        num(r.loss_fit.intercept) + " W; the user value is used");
  } else {
    if (!can_fit)
      throw IdentificationError("no_load_sweep", "needs at least two points when mechanical_loss is not given");
    if (!(r.loss_fit.intercept > 0.0))
      throw IdentificationError("no_load_sweep", "the loss line's intercept (mechanical loss) is " +
                                                     num(r.loss_fit.intercept) + " W, not > 0");
    r.mechanical_loss = r.loss_fit.intercept;
    r.mechanical_loss_from_fit = true;
  }

  // --- deceleration test: at speed omega the run-down slope is set by P_mec = J omega |dOmega/dt|.
  require_positive("deceleration_speed", m.deceleration_speed);
  require_positive("deceleration_slope", m.deceleration_slope);
  require_positive("deceleration_interval", m.deceleration_interval);
  r.J = r.mechanical_loss / (m.deceleration_speed * m.deceleration_slope);
  r.Cf = r.J / m.deceleration_interval;  // eq. 2.32: a mechanical time constant J / Cf = dt

  MotorParameters check = r.apply_to(MotorParameters{});
  const auto errors = validate(check);
  if (!errors.empty()) throw IdentificationError("result", errors.front());
  return r;
}

}  // namespace drivebench::core
