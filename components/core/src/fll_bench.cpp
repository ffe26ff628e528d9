#include "drivebench/core/fll_bench.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "drivebench/core/mesogi_fll.hpp"
#include "drivebench/core/sogi.hpp"
#include "drivebench/core/thd.hpp"

namespace drivebench::core {
namespace {

/// splitmix64 + Box-Muller: a fixed, portable generator, so a bench run with
/// noise gives the same doubles on every standard library.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : state_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(bits() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(bits() >> 11) * 0x1.0p-53;          // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return r * std::cos(kTwoPi * u2);
  }

 private:
  std::uint64_t bits() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

struct Sample {
  double alpha, beta, frequency;
};

}  // namespace

FllBenchResult run_fll_bench(const FllBenchConfig& c, FllBenchTrace* trace) {
  if (!(c.fs > 0.0) || !(c.f0 > 0.0) || !(c.f1 > 0.0) || !(c.f1 < 0.5 * c.fs) || !(c.f0 < 0.5 * c.fs))
    throw std::invalid_argument("FllBenchConfig: need 0 < f0, f1 < fs/2");
  if (!(c.t_step >= 0.0) || !(c.t_end > c.t_step + c.steady_delay))
    throw std::invalid_argument("FllBenchConfig: need 0 <= t_step and t_step + steady_delay < t_end");
  if (!(c.amplitude > 0.0) || !(c.noise >= 0.0) || !std::isfinite(c.dc))
    throw std::invalid_argument("FllBenchConfig: need amplitude > 0, noise >= 0, finite dc");
  for (const auto& h : c.harmonics)
    if (h.order < 2 || !std::isfinite(h.amplitude) || !std::isfinite(h.phase))
      throw std::invalid_argument("FllBenchConfig: harmonic orders must be >= 2, amplitudes and phases finite");

  const double dt = 1.0 / c.fs;
  const auto n_total = static_cast<std::uint32_t>(std::lround(c.t_end * c.fs));
  // Steady-state window: from t_step + steady_delay, an integer number of f1 periods.
  const auto n_start = static_cast<std::uint32_t>(std::lround((c.t_step + c.steady_delay) * c.fs));
  const int periods = static_cast<int>(std::floor((n_total - n_start) * dt * c.f1 + 1e-9));
  if (periods < 1) throw std::invalid_argument("FllBenchConfig: steady-state window shorter than one period");
  const auto n_window = static_cast<std::uint32_t>(std::lround(periods * c.fs / c.f1));

  SogiFllConfig sc;
  sc.k = c.k;
  sc.gamma = c.gamma;
  sc.f_init = c.f0;
  sc.f_max = std::max(200.0, 2.0 * std::max(c.f0, c.f1));
  MesogiFllConfig mc;
  mc.k = c.k;
  mc.gamma = c.gamma;
  mc.omega_f = c.omega_f;
  mc.harmonics = c.mesogi_harmonics;
  mc.f_init = c.f0;
  mc.f_max = sc.f_max;
  const bool mesogi = c.estimator == FllBenchConfig::Estimator::MesogiFll;
  SogiFll sogi(sc);
  MesogiFll mesogi_fll(mc);
  GaussianNoise noise(c.seed);

  std::vector<double> in_w, alpha_w, beta_w;
  in_w.reserve(n_window);
  alpha_w.reserve(n_window);
  beta_w.reserve(n_window);
  if (trace != nullptr) {
    *trace = {};
    for (auto* v : {&trace->t, &trace->input, &trace->alpha, &trace->beta, &trace->frequency, &trace->input_frequency})
      v->reserve(n_total);
  }
  FllBenchResult r;
  double theta = 0.0, f_min = 1e300, f_max = -1e300, f_sum = 0.0, last_outside = c.t_step;
  for (std::uint32_t n = 1; n <= n_total; ++n) {
    const double t = n * dt;
    theta += kTwoPi * (t <= c.t_step ? c.f0 : c.f1) * dt;  // phase-continuous step
    double v = std::sin(theta) + c.dc;
    for (const auto& h : c.harmonics) v += h.amplitude * std::sin(h.order * theta + h.phase);
    if (c.noise > 0.0) v += c.noise * noise.next();
    v *= c.amplitude;
    Sample s;
    if (mesogi) {
      const auto o = mesogi_fll.step(v, dt);
      s = {o.alpha, o.beta, o.frequency};
    } else {
      const auto o = sogi.step(v, dt);
      s = {o.alpha, o.beta, o.frequency};
    }
    if (trace != nullptr) {
      trace->t.push_back(t);
      trace->input.push_back(v);
      trace->alpha.push_back(s.alpha);
      trace->beta.push_back(s.beta);
      trace->frequency.push_back(s.frequency);
      trace->input_frequency.push_back(t <= c.t_step ? c.f0 : c.f1);
    }
    if (t > c.t_step && std::abs(s.frequency - c.f1) > c.settle_band) last_outside = t;
    if (n > n_start && n <= n_start + n_window) {
      in_w.push_back(v);
      alpha_w.push_back(s.alpha);
      beta_w.push_back(s.beta);
      f_min = std::min(f_min, s.frequency);
      f_max = std::max(f_max, s.frequency);
      f_sum += s.frequency;
      r.ripple = std::max(r.ripple, std::abs(s.frequency - c.f1));
    }
    if (n == n_total) r.settled = std::abs(s.frequency - c.f1) <= c.settle_band;
  }
  auto percent = [&](const std::vector<double>& x, double& thd_out, double& dc_out) {
    const HarmonicContent h = harmonic_content(x, c.fs, c.f1);
    thd_out = 100.0 * h.thd;
    dc_out = h.fundamental > 0.0 ? 100.0 * std::abs(h.dc) / h.fundamental : 0.0;
  };
  percent(in_w, r.input_thd, r.input_dc);
  percent(alpha_w, r.alpha_thd, r.alpha_dc);
  percent(beta_w, r.beta_thd, r.beta_dc);
  r.ripple_pp = f_max - f_min;
  r.mean_frequency = f_sum / static_cast<double>(n_window);
  r.settling_time = last_outside - c.t_step;
  r.window_periods = periods;
  r.samples = n_total;
  return r;
}

FllBenchConfig table43_case(int case_number, FllBenchConfig::Estimator estimator) {
  if (case_number < 1 || case_number > 3) throw std::invalid_argument("Table 4.3 has cases 1, 2 and 3");
  FllBenchConfig c;
  c.estimator = estimator;
  if (case_number != 2) c.harmonics = {{5, 0.2, 0.0}, {7, 0.15, 0.0}, {11, 0.1, 0.0}};
  if (case_number != 1) c.dc = 0.1;
  return c;
}

Table43Reference table43_reference(int case_number, FllBenchConfig::Estimator estimator) {
  // Thesis Table 4.3 (THD %, DC %, ripple Hz).
  static constexpr std::array<Table43Reference, 3> sogi{{
      {3.33, 0.0, 0.72, 0.0, 0.4}, {0.66, 0.0, 0.83, 7.0, 0.565}, {3.4, 0.0, 1.1, 7.0, 0.56}}};
  static constexpr std::array<Table43Reference, 3> mesogi{{
      {0.42, 0.0, 0.23, 0.0, 0.048}, {0.14, 0.0, 0.12, 0.0, 0.0}, {0.42, 0.0, 0.23, 0.0, 0.048}}};
  if (case_number < 1 || case_number > 3) throw std::invalid_argument("Table 4.3 has cases 1, 2 and 3");
  const auto i = static_cast<std::size_t>(case_number - 1);
  return estimator == FllBenchConfig::Estimator::SogiFll ? sogi[i] : mesogi[i];
}

}  // namespace drivebench::core
