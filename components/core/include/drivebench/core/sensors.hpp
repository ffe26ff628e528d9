#pragma once
// Current and voltage sensors of the bench (LA 55-P behind an adaptation card
// with gain, DC-offset regulation and filtering, then the ADC).
// Signal chain per channel, all stages off by default (ideal sensor):
//   analog x (+ injected current harmonics)
//   -> first-order anti-alias filter, cut-off fc, run on every plant sub-step,
//      exact for an input held over the sub-step: y += (1 - e^{-2 pi fc h}) (x - y)
//   -> (1 + gain_error) y + offset
//   -> + white Gaussian noise (noise_rms), drawn at each sample
//   -> ADC: clamp to [-range, range], round to the step 2 range / 2^bits.
// Noise: std::mt19937_64 seeded with SensorConfig::seed and a Box-Muller
// transform written here (std::normal_distribution is implementation-defined),
// so a run is bit-for-bit repeatable.
// Injected current harmonics (measurement only, the motor does not see them):
// with the true current i_s = |i| e^{j theta} (alpha-beta, amplitude-invariant)
// the sensor sees i_s + |i| (a5 e^{-j5 theta} + a7 e^{j7 theta} + a11 e^{-j11 theta}),
// i.e. balanced 5th (negative sequence), 7th (positive) and 11th (negative)
// harmonics phase-locked to the fundamental: phase a gets a_n |i| cos(n theta).
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

struct SensorChannelConfig {
  double gain_error = 0.0;     ///< relative (0.01 = reads 1 % high); > -1
  double offset = 0.0;         ///< DC offset, channel units (A or V)
  double noise_rms = 0.0;      ///< white-noise standard deviation, channel units, >= 0
  int adc_bits = 0;            ///< ADC resolution; 0 = not quantised; 1..32
  double adc_range = 0.0;      ///< ADC full scale +-range, channel units (> 0 when adc_bits > 0)
  double filter_cutoff = 0.0;  ///< Hz, first-order anti-alias filter; 0 = none
};

struct SensorConfig {
  std::array<SensorChannelConfig, 3> current;  ///< phases a, b, c, A
  std::array<SensorChannelConfig, 3> voltage;  ///< phase-to-neutral a, b, c, V
  SensorChannelConfig dc_voltage;              ///< DC link, V
  double harmonic_5 = 0.0;   ///< 5th harmonic amplitude injected into the measured currents, p.u. of the fundamental
  double harmonic_7 = 0.0;   ///< 7th, p.u.
  double harmonic_11 = 0.0;  ///< 11th, p.u.
  std::uint64_t seed = 20240719;  ///< noise generator seed
};

/// Empty when valid; otherwise human-readable problems.
std::vector<std::string> validate(const SensorConfig& c);

class Sensors {
 public:
  explicit Sensors(const SensorConfig& config);  ///< throws std::invalid_argument
  /// Filters start at the given analog values; the noise generator restarts from the seed.
  void reset(const Abc& i_abc, const Abc& v_abc, double vdc);
  /// True when some anti-alias filter needs advance() on every sub-step.
  bool filtering() const { return filtering_; }
  /// Feeds the analog signals held over a sub-step of length h.
  void advance(const AlphaBeta& i_s, const Abc& v_abc, double vdc, double h);
  struct Reading {
    Abc i_abc;
    Abc v_abc;
    double vdc;
  };
  /// The sampled values at this instant (draws noise when configured).
  Reading sample(const AlphaBeta& i_s, const Abc& v_abc, double vdc);
  /// Analog current seen by the sensor (true current + injected harmonics).
  Abc analog_current(const AlphaBeta& i_s) const;

 private:
  double finish(const SensorChannelConfig& c, double y);
  double gaussian();
  SensorConfig c_;
  bool filtering_ = false;
  bool harmonics_ = false;
  std::array<double, 7> y_{};  // filter states: i a,b,c, v a,b,c, vdc
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace drivebench::core
