#pragma once
// Harmonic content of a sampled steady-state signal by a DFT evaluated at the
// harmonics of a known fundamental. The window must span an integer number of
// periods of f1 (then the harmonic bins are leakage-free).
#include <cstddef>
#include <vector>

namespace drivebench::core {

struct HarmonicContent {
  double fundamental = 0.0;  ///< peak amplitude of the f1 component
  double dc = 0.0;           ///< mean value
  double thd = 0.0;          ///< sqrt(sum_{h>=2} A_h^2) / A_1 (ratio, not %)
};

/// x: samples at rate fs (Hz); f1: fundamental (Hz); orders 2..max_order are
/// summed (max_order = 0: every order below fs/2). throws std::invalid_argument
/// for an empty signal or non-positive rates.
HarmonicContent harmonic_content(const std::vector<double>& x, double fs, double f1, int max_order = 0);

/// Convenience: THD ratio only.
double thd(const std::vector<double>& x, double fs, double f1, int max_order = 0);

}  // namespace drivebench::core
