#include "drivebench/core/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace drivebench::core {

std::vector<std::string> validate(const SensorConfig& c) {
  std::vector<std::string> errors;
  auto check = [&](const std::string& name, const SensorChannelConfig& s) {
    auto err = [&](const std::string& what, double v) {
      std::ostringstream os;
      os << name << "." << what << " (got " << v << ")";
      errors.push_back(os.str());
    };
    if (!(s.gain_error > -1.0) || !std::isfinite(s.gain_error)) err("gain_error must be finite and > -1", s.gain_error);
    if (!std::isfinite(s.offset)) err("offset must be finite", s.offset);
    if (!(s.noise_rms >= 0.0) || !std::isfinite(s.noise_rms)) err("noise_rms must be finite and >= 0", s.noise_rms);
    if (s.adc_bits < 0 || s.adc_bits > 32) err("adc_bits must be 0 (off) or 1..32", s.adc_bits);
    if (s.adc_bits > 0 && (!(s.adc_range > 0.0) || !std::isfinite(s.adc_range)))
      err("adc_range must be finite and > 0 when adc_bits > 0", s.adc_range);
    if (!(s.filter_cutoff >= 0.0) || !std::isfinite(s.filter_cutoff))
      err("filter_cutoff must be finite and >= 0 Hz", s.filter_cutoff);
  };
  const char* ph = "abc";
  for (int k = 0; k < 3; ++k) {
    check(std::string("current.") + ph[k], c.current[k]);
    check(std::string("voltage.") + ph[k], c.voltage[k]);
  }
  check("dc_voltage", c.dc_voltage);
  for (double h : {c.harmonic_5, c.harmonic_7, c.harmonic_11})
    if (!std::isfinite(h) || h < 0.0) {
      std::ostringstream os;
      os << "harmonic amplitudes must be finite and >= 0 (got " << h << ")";
      errors.push_back(os.str());
    }
  return errors;
}

Sensors::Sensors(const SensorConfig& config) : c_(config) {
  const auto errors = validate(config);
  if (!errors.empty()) {
    std::string msg = "Sensors: invalid sensor config:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
  for (int k = 0; k < 3; ++k)
    filtering_ = filtering_ || c_.current[k].filter_cutoff > 0.0 || c_.voltage[k].filter_cutoff > 0.0;
  filtering_ = filtering_ || c_.dc_voltage.filter_cutoff > 0.0;
  harmonics_ = c_.harmonic_5 > 0.0 || c_.harmonic_7 > 0.0 || c_.harmonic_11 > 0.0;
  reset(Abc::Zero(), Abc::Zero(), 0.0);
}

void Sensors::reset(const Abc& i_abc, const Abc& v_abc, double vdc) {
  for (int k = 0; k < 3; ++k) {
    y_[k] = i_abc[k];
    y_[3 + k] = v_abc[k];
  }
  y_[6] = vdc;
  rng_.seed(c_.seed);
  has_spare_ = false;
  spare_ = 0.0;
}

Abc Sensors::analog_current(const AlphaBeta& i_s) const {
  if (!harmonics_) return inverse_clarke(i_s);
  const double mag = i_s.norm();
  const double th = std::atan2(i_s[1], i_s[0]);
  AlphaBeta h = AlphaBeta::Zero();
  auto add = [&](double a, int n) {  // n > 0 positive sequence, n < 0 negative
    if (a > 0.0) h += a * mag * AlphaBeta(std::cos(n * th), std::sin(n * th));
  };
  add(c_.harmonic_5, -5);
  add(c_.harmonic_7, 7);
  add(c_.harmonic_11, -11);
  return inverse_clarke(i_s + h);
}

void Sensors::advance(const AlphaBeta& i_s, const Abc& v_abc, double vdc, double h) {
  if (!filtering_) return;
  const Abc i = analog_current(i_s);
  auto lag = [h](double& y, double x, double fc) {
    y = fc > 0.0 ? y + (1.0 - std::exp(-kTwoPi * fc * h)) * (x - y) : x;
  };
  for (int k = 0; k < 3; ++k) {
    lag(y_[k], i[k], c_.current[k].filter_cutoff);
    lag(y_[3 + k], v_abc[k], c_.voltage[k].filter_cutoff);
  }
  lag(y_[6], vdc, c_.dc_voltage.filter_cutoff);
}

double Sensors::gaussian() {
  // Box-Muller on 53-bit uniforms from mt19937_64 (portable sequence).
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;  // (0, 1]
  const double u2 = static_cast<double>(rng_() >> 11) * kScale;          // [0, 1)
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

double Sensors::finish(const SensorChannelConfig& c, double y) {
  double x = (1.0 + c.gain_error) * y + c.offset;
  if (c.noise_rms > 0.0) x += c.noise_rms * gaussian();
  if (c.adc_bits > 0) {
    const double q = 2.0 * c.adc_range / std::ldexp(1.0, c.adc_bits);
    x = std::clamp(x, -c.adc_range, c.adc_range);
    x = q * std::round(x / q);
  }
  return x;
}

Sensors::Reading Sensors::sample(const AlphaBeta& i_s, const Abc& v_abc, double vdc) {
  Reading r;
  const Abc i = analog_current(i_s);
  for (int k = 0; k < 3; ++k) {
    const double yi = c_.current[k].filter_cutoff > 0.0 ? y_[k] : i[k];
    const double yv = c_.voltage[k].filter_cutoff > 0.0 ? y_[3 + k] : v_abc[k];
    r.i_abc[k] = finish(c_.current[k], yi);
    r.v_abc[k] = finish(c_.voltage[k], yv);
  }
  r.vdc = finish(c_.dc_voltage, c_.dc_voltage.filter_cutoff > 0.0 ? y_[6] : vdc);
  return r;
}

}  // namespace drivebench::core
