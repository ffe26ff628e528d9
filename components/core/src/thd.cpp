#include "drivebench/core/thd.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace drivebench::core {
namespace {

/// Peak amplitude of the component at frequency f: |2/N sum x[n] e^{-j 2 pi f n / fs}|.
/// The phasor is advanced by complex multiplication (rounding drift ~1e-13 over
/// 1e4 samples) to avoid one sin/cos per sample and order.
double amplitude_at(const std::vector<double>& x, double fs, double f) {
  const double w = 2.0 * std::numbers::pi * f / fs;
  const std::complex<double> step(std::cos(w), -std::sin(w));
  std::complex<double> phasor(1.0, 0.0), acc(0.0, 0.0);
  for (double v : x) {
    acc += v * phasor;
    phasor *= step;
  }
  return 2.0 * std::abs(acc) / static_cast<double>(x.size());
}

}  // namespace

HarmonicContent harmonic_content(const std::vector<double>& x, double fs, double f1, int max_order) {
  if (x.empty()) throw std::invalid_argument("harmonic_content: empty signal");
  if (!(fs > 0.0) || !(f1 > 0.0) || !(f1 < 0.5 * fs)) throw std::invalid_argument("harmonic_content: need 0 < f1 < fs/2");
  HarmonicContent r;
  double sum = 0.0;
  for (double v : x) sum += v;
  r.dc = sum / static_cast<double>(x.size());
  r.fundamental = amplitude_at(x, fs, f1);
  const int nyquist_order = static_cast<int>(std::ceil(0.5 * fs / f1)) - 1;
  const int top = max_order > 0 ? std::min(max_order, nyquist_order) : nyquist_order;
  double h2 = 0.0;
  for (int h = 2; h <= top; ++h) {
    const double a = amplitude_at(x, fs, h * f1);
    h2 += a * a;
  }
  r.thd = r.fundamental > 0.0 ? std::sqrt(h2) / r.fundamental : 0.0;
  return r;
}

double thd(const std::vector<double>& x, double fs, double f1, int max_order) {
  return harmonic_content(x, fs, f1, max_order).thd;
}

}  // namespace drivebench::core
