#include "drivebench/core/commissioning.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace drivebench::core {

namespace {

using cd = std::complex<double>;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%x", v);
  return b;
}

/// T-equivalent per-phase impedance at stator pulsation w and slip s (Lr = Ls).
cd t_model(double Rs, double Ls, double M, double Rr, double w, double s) {
  return cd(Rs, w * Ls) + (w * M) * (w * M) / cd(Rr / s, w * Ls);
}

}  // namespace

Nameplate Nameplate::of(const MotorParameters& m) {
  return {m.name, m.rated_power, m.rated_voltage, m.rated_current, m.rated_speed, m.rated_frequency, m.pole_pairs};
}

const char* to_string(CommissioningStage s) {
  switch (s) {
    case CommissioningStage::DcTest: return "dc test";
    case CommissioningStage::Standstill: return "standstill test";
    case CommissioningStage::Acceleration: return "acceleration";
    case CommissioningStage::NoLoad: return "no-load test";
    case CommissioningStage::CoastDown: return "deceleration test";
    case CommissioningStage::Done: return "done";
    case CommissioningStage::Aborted: return "aborted";
  }
  return "?";
}

std::vector<std::string> validate(const CommissioningConfig& c) {
  std::vector<std::string> p;
  auto positive = [&](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) p.push_back(std::string(field) + " must be > 0 (got " + num(v) + ")");
  };
  auto non_negative = [&](const char* field, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) p.push_back(std::string(field) + " must be >= 0 (got " + num(v) + ")");
  };
  const Nameplate& n = c.nameplate;
  positive("nameplate.rated_voltage", n.rated_voltage);
  positive("nameplate.rated_current", n.rated_current);
  positive("nameplate.rated_frequency", n.rated_frequency);
  if (n.pole_pairs < 1) p.push_back("nameplate.pole_pairs must be >= 1 (got " + std::to_string(n.pole_pairs) + ")");
  non_negative("dc_current", c.dc_current);
  positive("dc_time", c.dc_time);
  non_negative("rest_time", c.rest_time);
  if (c.injection_frequencies.empty()) p.push_back("injection_frequencies must name at least one frequency");
  for (double f : c.injection_frequencies) positive("injection_frequencies[]", f);
  non_negative("injection_current", c.injection_current);
  if (c.injection_periods < 1) p.push_back("injection_periods must be >= 1");
  non_negative("brake_torque", c.brake_torque);
  positive("ramp_time", c.ramp_time);
  if (!c.standstill && c.no_load_voltages.empty()) p.push_back("no_load_voltages must name at least one voltage");
  for (double v : c.no_load_voltages)
    if (!(v > 0.0 && v <= 1.1)) p.push_back("no_load_voltages[] must be in (0, 1.1] of the rated voltage (got " + num(v) + ")");
  positive("settle_time", c.settle_time);
  if (c.no_load_periods < 1) p.push_back("no_load_periods must be >= 1");
  if (!(c.coast_end_fraction > 0.0 && c.coast_end_fraction < 1.0)) p.push_back("coast_end_fraction must be in (0, 1) (got " + num(c.coast_end_fraction) + ")");
  positive("coast_max_time", c.coast_max_time);
  non_negative("limits.max_current", c.limits.max_current);
  non_negative("limits.max_voltage", c.limits.max_voltage);
  non_negative("limits.max_speed", c.limits.max_speed);
  positive("limits.standstill_speed", c.limits.standstill_speed);
  return p;
}

CommissioningRun::CommissioningRun(const CommissioningConfig& config, double dt) : c_(config), dt_(dt) {
  const auto problems = validate(c_);
  if (!problems.empty()) throw std::invalid_argument("commissioning: " + problems.front());
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("commissioning: control period must be > 0 s");
  const double rated_peak_i = std::sqrt(2.0) * c_.nameplate.rated_current;
  const double rated_peak_v = std::sqrt(2.0) * c_.nameplate.rated_voltage;
  if (c_.dc_current == 0.0) c_.dc_current = rated_peak_i;
  if (c_.injection_current == 0.0) c_.injection_current = rated_peak_i;
  max_current_ = c_.limits.max_current > 0.0 ? c_.limits.max_current : 2.0 * rated_peak_i;
  max_voltage_ = c_.limits.max_voltage > 0.0 ? c_.limits.max_voltage : 1.05 * rated_peak_v;
  max_speed_ = c_.limits.max_speed > 0.0 ? c_.limits.max_speed : 1.15 * kTwoPi * c_.nameplate.rated_frequency / c_.nameplate.pole_pairs;
  if (c_.dc_current > max_current_ || c_.injection_current > max_current_)
    throw std::invalid_argument("commissioning: the test currents exceed limits.max_current (" + num(max_current_) + " A)");
  no_load_order_ = c_.no_load_voltages;
  // Highest voltage first: the run-up ends at rated flux, and the last point
  // (lowest voltage) is where the coast-down starts.
  std::sort(no_load_order_.begin(), no_load_order_.end(), std::greater<>());
  reset();
}

void CommissioningRun::reset() {
  stage_ = CommissioningStage::DcTest;
  abort_reason_.clear();
  record_ = {};
  stage_t0_ = 0.0;
  started_ = false;
  enabled_steps_ = 0;
  dc_integral_ = dc_v_sum_ = dc_i_sum_ = 0.0;
  dc_n_ = 0;
  rs_estimate_ = 0.0;
  index_ = 0;
  phase_ = 0;
  phase_samples_ = 0;
  amplitude_ = theta_ = frequency_ = 0.0;
  acc_ = {};
  coast_start_speed_ = 0.0;
}

int CommissioningRun::samples_per_period(double f) const {
  return std::max(4, static_cast<int>(std::lround(1.0 / (f * dt_))));
}

double CommissioningRun::planned_duration() const {
  double d = c_.dc_time + c_.rest_time;
  for (double f : c_.injection_frequencies) {
    const double T = samples_per_period(f) * dt_;
    const double fu = 1.0 / T;
    d += T * (std::max(1.0, std::ceil(0.15 * fu)) + std::max(1.0, std::ceil(0.3 * fu)) +
              std::max<double>(c_.injection_periods, std::ceil(0.1 * fu)));
  }
  if (!c_.standstill) {
    const double T = samples_per_period(c_.nameplate.rated_frequency) * dt_;
    d += c_.rest_time + c_.ramp_time + static_cast<double>(no_load_order_.size()) * (c_.settle_time + c_.no_load_periods * T) + c_.coast_max_time;
  }
  return d;
}

void CommissioningRun::enter(CommissioningStage s, double t) {
  stage_ = s;
  stage_t0_ = t;
  index_ = 0;
  phase_ = 0;
  phase_samples_ = 0;
}

CommissioningOutput CommissioningRun::abort(const std::string& reason) {
  abort_reason_ = std::string(to_string(stage_)) + ": " + reason;
  stage_ = CommissioningStage::Aborted;
  enabled_steps_ = 0;
  return disabled(0.0);
}

CommissioningOutput CommissioningRun::disabled(double load) {
  enabled_steps_ = 0;
  CommissioningOutput o;
  o.inverter.enable = false;
  o.load_torque = load;
  return o;
}

CommissioningOutput CommissioningRun::command(const AlphaBeta& v_in, double vdc, double load) {
  // Voltage limit: clamp the vector (the limit is on the commanded phase peak).
  AlphaBeta v = v_in;
  const double mag = v.norm();
  if (mag > max_voltage_) v *= max_voltage_ / mag;
  CommissioningOutput o;
  o.inverter.enable = true;
  o.inverter.kind = InverterCommand::Kind::Duty;
  // Min-max common-mode injection (equivalent to space-vector modulation):
  // linear up to vdc / sqrt(3) phase peak, which a 560 V link needs for the
  // 325 V of a 230 V motor (sine-triangle would saturate at vdc / 2 = 280 V).
  const Abc v_abc = inverse_clarke(v);
  const double cm = -0.5 * (v_abc.maxCoeff() + v_abc.minCoeff());
  for (int x = 0; x < 3; ++x) o.inverter.duty[x] = std::clamp(0.5 + (v_abc[x] + cm) / vdc, 0.0, 1.0);
  o.load_torque = load;
  ++enabled_steps_;
  return o;
}

void CommissioningRun::accumulate(Phasors& p, const CommissioningInput& in, bool single_axis) const {
  const AlphaBeta i = clarke(in.i_abc);
  const AlphaBeta v = clarke(in.v_abc);
  // Currents are sampled at t_k; the measured voltage is the mean over the
  // period ending at t_k, i.e. it belongs to t_k - dt/2 (half a sample at
  // 50 Hz and 10 kHz is 16 mrad, which would move the no-load power by
  // several watts). The mean's attenuation, sinc(w dt / 2) - 1 < 1e-4, is neglected.
  const cd ri = std::polar(1.0, -p.omega * (in.t - p.t0));
  const cd rv = std::polar(1.0, -p.omega * (in.t - 0.5 * dt_ - p.t0));
  if (single_axis) {
    p.i += i[0] * ri;
    p.v += v[0] * rv;
  } else {
    p.i += cd(i[0], i[1]) * ri;
    p.v += cd(v[0], v[1]) * rv;
  }
  p.speed += in.speed;
  ++p.n;
}

ImpedancePoint CommissioningRun::point(const Phasors& p, bool single_axis, double slip) const {
  // Single axis: x_alpha = Re(X e^{jwt}) so X = 2 mean(x_alpha e^{-jwt});
  // rotating: x_alpha + j x_beta = X e^{jwt} (amplitude-invariant Clarke, X = phase peak).
  const double k = (single_axis ? 2.0 : 1.0) / std::max(1, p.n);
  const cd V = p.v * k, I = p.i * k;
  ImpedancePoint pt;
  pt.frequency = p.omega / kTwoPi;
  pt.slip = slip;
  pt.impedance = std::abs(I) > 0.0 ? V / I : cd(0.0, 0.0);
  pt.voltage = std::abs(V) / std::sqrt(2.0);
  pt.current = std::abs(I) / std::sqrt(2.0);
  if (!single_axis) {
    const cd S = 1.5 * V * std::conj(I);  // three-phase complex power, amplitude-invariant scaling
    pt.power = S.real();
    pt.reactive_power = S.imag();
  }
  pt.speed = p.speed / std::max(1, p.n);
  return pt;
}

CommissioningOutput CommissioningRun::step(const CommissioningInput& in) {
  if (finished()) return disabled(0.0);
  if (!started_) {
    started_ = true;
    stage_t0_ = in.t;
    if (in.faults != 0) return abort("the plant has latched faults " + hex(in.faults) + "; reset them before an identification run");
  }
  // Limits, checked on every sample.
  const bool finite = in.i_abc.allFinite() && in.v_abc.allFinite() && std::isfinite(in.v_dc) && std::isfinite(in.speed);
  if (!finite) return abort("non-finite measurement at t = " + num(in.t) + " s");
  const double i_peak = in.i_abc.cwiseAbs().maxCoeff();
  if (i_peak > max_current_) return abort("phase current " + num(i_peak) + " A exceeds limits.max_current " + num(max_current_) + " A");
  // The voltage command is clamped to max_voltage; a measured voltage well
  // above it means the plant does not do what it is told.
  const double v_peak = in.v_abc.cwiseAbs().maxCoeff();
  if (v_peak > 1.25 * max_voltage_ + 10.0)
    return abort("measured phase voltage " + num(v_peak) + " V exceeds limits.max_voltage " + num(max_voltage_) + " V");
  if (std::fabs(in.speed) > max_speed_) return abort("speed " + num(in.speed) + " rad/s exceeds limits.max_speed " + num(max_speed_) + " rad/s");
  const bool at_rest = stage_ == CommissioningStage::DcTest || stage_ == CommissioningStage::Standstill;
  if (at_rest && std::fabs(in.speed) > c_.limits.standstill_speed)
    return abort("the rotor turns (" + num(in.speed) + " rad/s > limits.standstill_speed " + num(c_.limits.standstill_speed) +
                 ") although it must stand still: is the brake holding?");
  // A command applies over the next period, so the plant reports it one sample later.
  if (enabled_steps_ >= 3 && !in.inverter_enabled) return abort("the plant disabled the inverter (fault bits " + hex(in.faults) + ")");
  if (stage_ != CommissioningStage::CoastDown && !(in.v_dc > 1.0)) return abort("no DC-link voltage (" + num(in.v_dc) + " V)");

  const double trel = in.t - stage_t0_;
  const double vdc = in.v_dc;
  const double tmid = in.t + 0.5 * dt_;  // the command holds over [t, t + dt]
  switch (stage_) {
    case CommissioningStage::DcTest: {
      // PI on i_alpha: proportional gain 10 % of the nameplate impedance,
      // integral corner 40 rad/s (thesis motor: closed-loop poles near -20 +- 22j 1/s).
      const double z_base = c_.nameplate.rated_voltage / c_.nameplate.rated_current;
      const double kp = 0.1 * z_base, ki = kp * 40.0;
      const double e = c_.dc_current - clarke(in.i_abc)[0];
      dc_integral_ = std::clamp(dc_integral_ + ki * e * dt_, -max_voltage_, max_voltage_);
      const double v = std::clamp(kp * e + dc_integral_, -max_voltage_, max_voltage_);
      if (trel >= c_.dc_time * 0.7) {
        dc_v_sum_ += clarke(in.v_abc)[0];
        dc_i_sum_ += clarke(in.i_abc)[0];
        ++dc_n_;
      }
      if (trel >= c_.dc_time && dc_n_ > 0) {
        record_.dc_voltage = dc_v_sum_ / dc_n_;
        record_.dc_current = dc_i_sum_ / dc_n_;
        if (!(record_.dc_current > 0.5 * c_.dc_current))
          return abort("the DC current reached only " + num(record_.dc_current) + " A of " + num(c_.dc_current) + " A (voltage limit " + num(max_voltage_) + " V?)");
        rs_estimate_ = record_.dc_voltage / record_.dc_current;
        if (!(rs_estimate_ > 0.0)) return abort("non-positive DC resistance " + num(rs_estimate_) + " ohm");
        enter(CommissioningStage::Standstill, in.t);
        return command(AlphaBeta::Zero(), vdc, c_.brake_torque);
      }
      return command(AlphaBeta(v, 0.0), vdc, c_.brake_torque);
    }
    case CommissioningStage::Standstill: {
      if (phase_ == 0) {  // rest: zero vector, the DC-test current decays
        if (trel < c_.rest_time) return command(AlphaBeta::Zero(), vdc, c_.brake_torque);
        phase_ = 1;
        phase_samples_ = 0;
        frequency_ = 1.0 / (samples_per_period(c_.injection_frequencies[0]) * dt_);
        // |Z| >= Rs at any frequency, so this first amplitude cannot overshoot the test current.
        amplitude_ = c_.injection_current * rs_estimate_;
        acc_.t0 = in.t;
      }
      const int N = samples_per_period(frequency_);
      const double f = frequency_;
      const int n_probe = N * static_cast<int>(std::max(1.0, std::ceil(0.15 * f)));
      const int n_settle = N * static_cast<int>(std::max(1.0, std::ceil(0.3 * f)));
      const int n_meas = N * static_cast<int>(std::max<double>(c_.injection_periods, std::ceil(0.1 * f)));
      const double w = kTwoPi * f;
      // Phase 1 probes |Z| over its last period at a safe amplitude, phase 2
      // settles at the amplitude that gives the test current, phase 3 measures.
      if (phase_ == 1 && phase_samples_ == n_probe - N) acc_.clear(w);
      if (phase_ == 3 && phase_samples_ == 0) acc_.clear(w);
      if (phase_ == 1 || phase_ == 3) accumulate(acc_, in, true);
      ++phase_samples_;
      if (phase_ == 1 && phase_samples_ >= n_probe) {
        const double i_amp = 2.0 * std::abs(acc_.i) / std::max(1, acc_.n);
        const double gain = i_amp > 0.0 ? c_.injection_current / i_amp : 5.0;
        amplitude_ = std::min(amplitude_ * std::clamp(gain, 0.2, 5.0), max_voltage_);
        phase_ = 2;
        phase_samples_ = 0;
      } else if (phase_ == 2 && phase_samples_ >= n_settle) {
        phase_ = 3;
        phase_samples_ = 0;
      } else if (phase_ == 3 && phase_samples_ >= n_meas) {
        const ImpedancePoint pt = point(acc_, true, 1.0);
        record_.standstill.push_back(pt);
        if (++index_ >= c_.injection_frequencies.size()) {
          if (c_.standstill) {
            stage_ = CommissioningStage::Done;
            return disabled(0.0);
          }
          enter(CommissioningStage::Acceleration, in.t);
          return command(AlphaBeta::Zero(), vdc, 0.0);
        }
        // Next frequency, from the impedance just measured (|Z| grows with f at standstill).
        frequency_ = 1.0 / (samples_per_period(c_.injection_frequencies[index_]) * dt_);
        amplitude_ = std::min(c_.injection_current * std::abs(pt.impedance), max_voltage_);
        acc_.t0 = in.t + dt_;
        phase_ = 1;
        phase_samples_ = 0;
        return command(AlphaBeta(amplitude_ * std::cos(kTwoPi * frequency_ * (tmid - acc_.t0)), 0.0), vdc, c_.brake_torque);
      }
      return command(AlphaBeta(amplitude_ * std::cos(w * (tmid - acc_.t0)), 0.0), vdc, c_.brake_torque);
    }
    case CommissioningStage::Acceleration: {
      if (phase_ == 0) {  // rest, brake released
        if (trel < c_.rest_time) return command(AlphaBeta::Zero(), vdc, 0.0);
        phase_ = 1;
        theta_ = 0.0;
        amplitude_ = 0.0;
        stage_t0_ = in.t;
      }
      const double f_rated = 1.0 / (samples_per_period(c_.nameplate.rated_frequency) * dt_);
      const double ramp = std::min(1.0, (in.t - stage_t0_) / c_.ramp_time);
      const double f = f_rated * ramp;
      // V/f with an IR boost from the measured Rs (half the DC-test current).
      const double boost = 0.5 * rs_estimate_ * c_.dc_current;
      const double v_rated = std::sqrt(2.0) * c_.nameplate.rated_voltage * no_load_order_.front();
      amplitude_ = boost + (v_rated - boost) * ramp;
      const double th = theta_ + 0.5 * kTwoPi * f * dt_;
      theta_ += kTwoPi * f * dt_;
      if (ramp >= 1.0) {
        enter(CommissioningStage::NoLoad, in.t + dt_);
        frequency_ = f_rated;
        acc_.t0 = in.t + dt_;
        acc_.clear(kTwoPi * f_rated);
        acc_.t0 = in.t + dt_;
      }
      return command(amplitude_ * AlphaBeta(std::cos(th), std::sin(th)), vdc, 0.0);
    }
    case CommissioningStage::NoLoad: {
      // The applied angle is theta_ + w (t - t0): continuous with the ramp, and
      // the DFT reference of both phasors.
      const double w = kTwoPi * frequency_;
      const int N = samples_per_period(frequency_);
      const double target = std::sqrt(2.0) * c_.nameplate.rated_voltage * no_load_order_[index_];
      const int n_settle = static_cast<int>(std::lround(c_.settle_time / dt_));
      if (phase_ == 0) {
        // Move to the new voltage over the first half of the settle time.
        const double a = std::min(1.0, phase_samples_ / (0.5 * n_settle));
        const double from = index_ == 0 ? target : std::sqrt(2.0) * c_.nameplate.rated_voltage * no_load_order_[index_ - 1];
        amplitude_ = from + (target - from) * a;
        if (++phase_samples_ >= n_settle) {
          phase_ = 1;
          phase_samples_ = 0;
          const double t0 = acc_.t0;
          acc_.clear(w);
          acc_.t0 = t0;
        }
      } else {
        amplitude_ = target;
        accumulate(acc_, in, false);
        if (++phase_samples_ >= N * c_.no_load_periods) {
          const double omega_sync = w / c_.nameplate.pole_pairs;
          ImpedancePoint pt = point(acc_, false, 0.0);
          pt.slip = (omega_sync - pt.speed) / omega_sync;
          if (pt.speed < 0.8 * omega_sync)
            return abort("the motor runs at " + num(pt.speed) + " rad/s, below 80 % of the synchronous " + num(omega_sync) + " rad/s: is a load or brake acting?");
          if (!(pt.slip > 0.0))
            return abort("measured slip " + num(pt.slip) + " is not positive at no load: check pole_pairs and the encoder direction");
          record_.no_load.push_back(pt);
          phase_ = 0;
          phase_samples_ = 0;
          if (++index_ >= no_load_order_.size()) {
            const double start = pt.speed;
            enter(CommissioningStage::CoastDown, in.t + dt_);
            coast_start_speed_ = start;
            return disabled(0.0);
          }
        }
      }
      const double th = theta_ + w * (tmid - acc_.t0);
      return command(amplitude_ * AlphaBeta(std::cos(th), std::sin(th)), vdc, 0.0);
    }
    case CommissioningStage::CoastDown: {
      if (trel >= 0.0) {
        record_.coast_time.push_back(trel);
        record_.coast_speed.push_back(in.speed);
      }
      if ((trel > 0.1 && in.speed < c_.coast_end_fraction * coast_start_speed_) || trel > c_.coast_max_time) {
        stage_ = CommissioningStage::Done;
      }
      return disabled(0.0);
    }
    case CommissioningStage::Done:
    case CommissioningStage::Aborted:
      break;
  }
  return disabled(0.0);
}

namespace {

struct TModelFit {
  double Ls = 0.0, M = 0.0, Rr = 0.0;
  std::vector<double> residuals;
  double rms = 0.0;
};

/// Levenberg-Marquardt on the log-parameters (all stay positive), relative
/// complex residuals so that the no-load points (hundreds of ohms) and the
/// standstill ones (tens) weigh alike.
TModelFit fit_t_model(double Rs, const std::vector<ImpedancePoint>& pts, double Ls0, double M0, double Rr0) {
  const int n = static_cast<int>(pts.size());
  auto residual = [&](const Eigen::Vector3d& x) {
    Eigen::VectorXd r(2 * n);
    const double Ls = std::exp(x[0]), M = std::exp(x[1]), Rr = std::exp(x[2]);
    for (int k = 0; k < n; ++k) {
      const auto& p = pts[static_cast<std::size_t>(k)];
      const cd d = (t_model(Rs, Ls, M, Rr, kTwoPi * p.frequency, p.slip) - p.impedance) / std::abs(p.impedance);
      r[2 * k] = d.real();
      r[2 * k + 1] = d.imag();
    }
    return r;
  };
  Eigen::Vector3d x(std::log(Ls0), std::log(M0), std::log(Rr0));
  Eigen::VectorXd r = residual(x);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < 200; ++it) {
    Eigen::MatrixXd J(2 * n, 3);
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d xp = x;
      xp[j] += 1e-7;
      J.col(j) = (residual(xp) - r) / 1e-7;
    }
    const Eigen::Matrix3d A = J.transpose() * J;
    const Eigen::Vector3d g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::Matrix3d Al = A;
      Al.diagonal() += lambda * A.diagonal().cwiseMax(1e-12);
      const Eigen::Vector3d dx = Al.ldlt().solve(-g);
      const Eigen::VectorXd rn = residual(x + dx);
      const double cn = rn.squaredNorm();
      if (std::isfinite(cn) && cn < cost) {
        const double gain = cost - cn;
        x += dx;
        r = rn;
        cost = cn;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
        if (dx.norm() < 1e-12 || gain < 1e-18) it = 1000;
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) break;
  }
  TModelFit f;
  f.Ls = std::exp(x[0]);
  f.M = std::exp(x[1]);
  f.Rr = std::exp(x[2]);
  for (int k = 0; k < n; ++k) f.residuals.push_back(std::hypot(r[2 * k], r[2 * k + 1]));
  f.rms = std::sqrt(cost / std::max(1, n));
  return f;
}

}  // namespace

CommissioningResult evaluate_commissioning(const CommissioningRecord& r, const Nameplate& np, const MotorParameters& base) {
  CommissioningResult out;
  if (!(r.dc_current > 0.0)) throw IdentificationError("dc_test", "no DC-test current was measured");
  out.Rs = r.dc_voltage / r.dc_current;
  if (!(out.Rs > 0.0)) throw IdentificationError("dc_test", "the DC test gives a non-positive resistance " + num(out.Rs) + " ohm");
  if (r.standstill.empty()) throw IdentificationError("standstill", "no standstill impedance was measured");

  std::vector<ImpedancePoint> pts = r.standstill;
  pts.insert(pts.end(), r.no_load.begin(), r.no_load.end());
  if (pts.size() < 2) throw IdentificationError("standstill", "the circuit fit needs at least two impedance points (got " + std::to_string(pts.size()) + ")");
  for (const auto& p : pts)
    if (!(std::abs(p.impedance) > 0.0) || !(p.slip > 0.0))
      throw IdentificationError("impedance", "a measured point has no current or a non-positive slip (f = " + num(p.frequency) + " Hz)");

  // Blocked-rotor approximations at the highest standstill frequency.
  const auto hi = std::max_element(r.standstill.begin(), r.standstill.end(), [](const auto& a, const auto& b) { return a.frequency < b.frequency; });
  out.Req = hi->impedance.real();
  out.Leq = hi->impedance.imag() / (kTwoPi * hi->frequency);

  // Initial guess: Ls from the no-load reactance (or the lowest standstill
  // frequency, where the rotor branch shunts least), a 93 % coupling, and Rr
  // from the blocked-rotor resistance.
  double Ls0;
  if (!r.no_load.empty()) {
    Ls0 = r.no_load.front().impedance.imag() / (kTwoPi * r.no_load.front().frequency);
  } else {
    const auto lo = std::min_element(r.standstill.begin(), r.standstill.end(), [](const auto& a, const auto& b) { return a.frequency < b.frequency; });
    Ls0 = 1.5 * lo->impedance.imag() / (kTwoPi * lo->frequency);
  }
  if (!(Ls0 > 0.0)) throw IdentificationError("impedance", "the measured reactance is not inductive");
  const double M0 = 0.93 * Ls0;
  const double Rr0 = std::max(0.1 * out.Rs, out.Req - out.Rs) * (Ls0 / M0) * (Ls0 / M0);
  const TModelFit fit = fit_t_model(out.Rs, pts, Ls0, M0, Rr0);
  out.Ls = fit.Ls;
  out.M = fit.M;
  out.Rr = fit.Rr;
  out.fit_residuals = fit.residuals;
  out.fit_rms = fit.rms;
  if (!(out.M < out.Ls)) throw IdentificationError("fit", "the circuit fit gives M " + num(out.M) + " H >= Ls " + num(out.Ls) + " H");
  if (fit.rms > 0.05) out.notes.push_back("the T-equivalent circuit fits the impedances only to " + num(100 * fit.rms) + " % rms (iron losses, saturation?)");

  out.J = base.J;
  out.Cf = base.Cf;
  if (!r.no_load.empty() && !r.coast_speed.empty()) {
    // Loss split: P0 - P_js = a V^2 + Cf Omega^2 / (1 - s): iron loss ~ V^2,
    // mechanical (viscous) Cf Omega^2, and the rotor Joule loss s P_ag makes
    // the air-gap share 1 / (1 - s) of it.
    const int n = static_cast<int>(r.no_load.size());
    Eigen::MatrixXd A(n, n >= 2 ? 2 : 1);
    Eigen::VectorXd y(n);
    std::vector<double> v2, pf;
    for (int k = 0; k < n; ++k) {
      const auto& p = r.no_load[static_cast<std::size_t>(k)];
      const double p_js = 3.0 * out.Rs * p.current * p.current;
      y[k] = p.power - p_js;
      const double mech = p.speed * p.speed / (1.0 - p.slip);
      if (n >= 2) {
        A(k, 0) = p.voltage * p.voltage;
        A(k, 1) = mech;
      } else {
        A(k, 0) = mech;
      }
      v2.push_back(p.voltage * p.voltage);
      pf.push_back(y[k]);
    }
    const Eigen::VectorXd sol = A.colPivHouseholderQr().solve(y);
    out.iron_loss_coefficient = n >= 2 ? sol[0] : 0.0;
    out.Cf = n >= 2 ? sol[1] : sol[0];
    const Eigen::VectorXd res = y - A * sol;
    out.loss_residuals.assign(res.data(), res.data() + res.size());
    if (n >= 2) out.loss_line = fit_line(v2, pf);
    out.mechanical_loss = out.Cf * r.no_load.front().speed * r.no_load.front().speed;
    if (!(out.Cf > 0.0)) throw IdentificationError("no_load", "the loss split gives a non-positive friction " + num(out.Cf) + " N m s/rad");
    if (out.iron_loss_coefficient < 0.0 && n >= 2)
      out.notes.push_back("no iron loss detected (fitted coefficient " + num(out.iron_loss_coefficient) + " W/V^2)");

    // Coast-down: J dOmega/dt = -Cf Omega, so ln Omega falls linearly at 1/tau.
    // The first 20 ms (stator current and flux dying out) are left out.
    const double w0 = r.coast_speed.front();
    std::vector<double> t, lw;
    for (std::size_t k = 0; k < r.coast_speed.size(); ++k)
      if (r.coast_time[k] >= 0.02 && r.coast_speed[k] > 0.05 * std::fabs(w0)) {
        t.push_back(r.coast_time[k]);
        lw.push_back(std::log(r.coast_speed[k]));
      }
    if (t.size() < 10) throw IdentificationError("coast_down", "too few coast-down samples above 5 % of the start speed (" + std::to_string(t.size()) + ")");
    const LineFit c = fit_line(t, lw);
    if (!(c.slope < 0.0)) throw IdentificationError("coast_down", "the speed did not decay during the coast-down");
    out.tau = -1.0 / c.slope;
    out.coast_rms_residual = c.rms_residual;
    out.J = out.Cf * out.tau;
    out.mechanics_identified = true;
  } else {
    out.notes.push_back("standstill run: J and Cf not identified, kept from the base motor (" + num(base.J) + " kg m^2, " + num(base.Cf) + " N m s/rad)");
  }

  MotorParameters m = base;
  m.name = np.name;
  m.rated_power = np.rated_power;
  m.rated_voltage = np.rated_voltage;
  m.rated_current = np.rated_current;
  m.rated_speed = np.rated_speed;
  m.rated_frequency = np.rated_frequency;
  m.pole_pairs = np.pole_pairs;
  m.Rs = out.Rs;
  m.Rr = out.Rr;
  m.Ls = out.Ls;
  m.Lr = out.Ls;
  m.M = out.M;
  m.J = out.J;
  m.Cf = out.Cf;
  const auto problems = validate(m);
  if (!problems.empty()) throw IdentificationError("result", problems.front());
  out.motor = m;
  return out;
}

}  // namespace drivebench::core
