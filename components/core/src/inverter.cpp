#include "drivebench/core/inverter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drivebench::core {

namespace {
double sign(double x) { return (x > 0.0) - (x < 0.0); }
}  // namespace

Inverter::Inverter(const InverterConfig& config) : c_(config) {
  if (!(c_.vdc > 0.0) || !std::isfinite(c_.vdc))
    throw std::invalid_argument("Inverter: vdc must be finite and > 0 V (got " + std::to_string(c_.vdc) + ")");
  if (!(c_.carrier_frequency > 0.0) || !std::isfinite(c_.carrier_frequency))
    throw std::invalid_argument("Inverter: carrier_frequency must be finite and > 0 Hz (got " +
                                std::to_string(c_.carrier_frequency) + ")");
  if (!(c_.dead_time >= 0.0) || !std::isfinite(c_.dead_time) || c_.dead_time * c_.carrier_frequency >= 0.5)
    throw std::invalid_argument("Inverter: dead_time must be >= 0 s and below half a carrier period (got " +
                                std::to_string(c_.dead_time) + ")");
  if (!(c_.device_drop >= 0.0) || !std::isfinite(c_.device_drop))
    throw std::invalid_argument("Inverter: device_drop must be finite and >= 0 V (got " +
                                std::to_string(c_.device_drop) + ")");
  reset();
}

void Inverter::reset() {
  duty_ = Abc::Constant(0.5);
  previous_ = Abc::Zero();
  t_start_ = 0.0;
  switching_states_ = false;
}

bool Inverter::valid(const InverterCommand& cmd) {
  switch (cmd.kind) {
    case InverterCommand::Kind::Duty:
      for (int k = 0; k < 3; ++k)
        if (!(cmd.duty[k] >= 0.0 && cmd.duty[k] <= 1.0)) return false;  // also rejects NaN
      return true;
    case InverterCommand::Kind::Switching:
      for (auto s : cmd.switches)
        if (s > 1) return false;
      return true;
  }
  return false;
}

void Inverter::latch(const InverterCommand& cmd, double t_start) {
  previous_ = duty_;
  t_start_ = t_start;
  switching_states_ = cmd.kind == InverterCommand::Kind::Switching;
  if (switching_states_) {
    duty_ = {double(cmd.switches[0]), double(cmd.switches[1]), double(cmd.switches[2])};
  } else {
    duty_ = cmd.duty;
  }
}

// Time the leg spends connected to +Vdc within [t, t + h].
double Inverter::high_time(int leg, double t, double h, double i) const {
  const double d = duty_[leg];
  const double td = c_.dead_time;
  const bool carrier = c_.model != InverterConfig::Model::Averaged && !switching_states_;
  if (!carrier) {
    if (switching_states_) {
      // Levels held over the period; dead time only at a change at t_start_.
      const double s = d >= 0.5 ? 1.0 : 0.0;
      const double s_prev = previous_[leg] >= 0.5 ? 1.0 : 0.0;
      double high = s * h;
      if (td > 0.0 && s != s_prev) {
        // Overlap of [t, t+h] with the dead interval [t_start_, t_start_ + td].
        const double overlap = std::max(0.0, std::min(t + h, t_start_ + td) - std::max(t, t_start_));
        if (s > 0.5 && i > 0.0) high -= overlap;        // rising edge late: lower diode still conducts
        else if (s < 0.5 && i < 0.0) high += overlap;   // falling edge late: upper diode still conducts
      }
      return high;
    }
    // Averaged: duty x h, minus the mean dead-time error.
    double de = 0.0;
    if (td > 0.0 && d > 0.0 && d < 1.0) de = -sign(i) * td * c_.carrier_frequency;
    return std::clamp(d + de, 0.0, 1.0) * h;
  }
  // Carrier PWM: integrate the high indicator exactly. Within a carrier
  // period [0, Tc) the leg is high on [ (1 - d) Tc/2 + dr, (1 + d) Tc/2 + df ]
  // where dead time delays the rising (i > 0) or falling (i < 0) edge.
  const double tc = 1.0 / c_.carrier_frequency;
  if (d <= 0.0) return 0.0;
  if (d >= 1.0) return h;
  double on = (1.0 - d) * 0.5 * tc, off = (1.0 + d) * 0.5 * tc;
  if (td > 0.0) {
    if (i > 0.0) on = std::min(on + td, off);
    else if (i < 0.0) off = std::min(off + td, tc);
  }
  const double width = off - on;
  // Cumulative high time from the start of carrier period n0 (keeps the numbers small).
  const double n0 = std::floor(t / tc);
  auto cumulative = [&](double tau) {  // tau measured from n0 * tc
    const double n = std::floor(tau / tc);
    const double r = tau - n * tc;
    return n * width + std::clamp(r - on, 0.0, width);
  };
  const double a = t - n0 * tc;
  return cumulative(a + h) - cumulative(a);
}

Abc Inverter::phase_voltages(double t, double h, const Abc& i_abc) const {
  Abc leg;
  for (int k = 0; k < 3; ++k) {
    const double high = high_time(k, t, h, i_abc[k]);
    leg[k] = c_.vdc * high / h - c_.device_drop * sign(i_abc[k]);
  }
  const double mean = (leg[0] + leg[1] + leg[2]) / 3.0;
  return leg - Abc::Constant(mean);
}

Abc sine_pwm_duty(const Abc& v_abc, double vdc) {
  Abc d;
  for (int k = 0; k < 3; ++k) d[k] = std::clamp(0.5 + v_abc[k] / vdc, 0.0, 1.0);
  return d;
}

Abc svpwm_duty(const Abc& v_abc, double vdc) {
  const double v0 = -0.5 * (v_abc.maxCoeff() + v_abc.minCoeff());
  Abc d;
  for (int k = 0; k < 3; ++k) d[k] = std::clamp(0.5 + (v_abc[k] + v0) / vdc, 0.0, 1.0);
  return d;
}

}  // namespace drivebench::core
