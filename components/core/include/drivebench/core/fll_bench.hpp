#pragma once
// Synthetic frequency-step bench of thesis section 4.3.3 (Table 4.3): a
// distorted single-phase current whose fundamental steps from f0 to f1 at
// t_step is fed to SOGI-FLL or MESOGI-FLL, and the steady state after the
// step is analysed (THD and DC of alpha/beta, frequency ripple, settling).
// Shared by the tests and the `drivebench fll-bench` CLI command.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

/// One harmonic of the bench input: amplitude * sin(order * theta + phase),
/// beside the fundamental sin(theta).
struct BenchHarmonic {
  int order = 5;
  double amplitude = 0.0;  ///< p.u. of the fundamental
  double phase = 0.0;      ///< rad, against the sine form
};

struct FllBenchConfig {
  enum class Estimator : std::uint8_t { SogiFll = 0, MesogiFll = 1 };
  Estimator estimator = Estimator::MesogiFll;
  double f0 = 50.0;       ///< Hz before the step
  double f1 = 55.0;       ///< Hz after the step
  double t_step = 1.0;    ///< s
  double t_end = 2.0;     ///< s
  double fs = 10000.0;    ///< sampling rate, Hz
  double amplitude = 1.0;  ///< fundamental peak (1 p.u.)
  /// The input is amplitude * (sin(theta) + sum a_h sin(h theta + phase_h) + dc) + noise.
  /// The sine form (all phases 0) is MATLAB/Simulink's sine-source form, the
  /// thesis' tool; the harmonic phases decide the size of the SOGI-FLL's
  /// harmonic frequency ripple (docs/estimators.md).
  std::vector<BenchHarmonic> harmonics;
  double dc = 0.0;        ///< DC offset, p.u.
  double noise = 0.0;     ///< white Gaussian noise sigma, p.u. (deterministic generator, seed below)
  std::uint64_t seed = 1;
  // Estimator parameters (Table 4.2 defaults).
  double k = 0.8;
  double gamma = 50.0;
  double omega_f = kTwoPi * 30.0;          ///< rad/s, MESOGI only
  std::vector<int> mesogi_harmonics{5, 7, 11};  ///< MESOGI only
  // Analysis.
  double steady_delay = 0.4;  ///< s after the step where the steady-state window starts
  double settle_band = 0.25;  ///< Hz, |f - f1| band for the settling time
};

struct FllBenchResult {
  // All THD and DC values in percent of the fundamental amplitude of that signal.
  double input_thd = 0.0, input_dc = 0.0;
  double alpha_thd = 0.0, alpha_dc = 0.0;
  double beta_thd = 0.0, beta_dc = 0.0;
  /// Hz, the frequency ripple of Table 4.3: max |f_est - f1| over the
  /// steady-state window (the issue's definition and the thesis' "maximum
  /// magnitude"; docs/estimators.md explains the choice against peak-to-peak).
  double ripple = 0.0;
  double ripple_pp = 0.0;       ///< Hz, peak-to-peak of f_est over the window (printed beside it)
  double mean_frequency = 0.0;  ///< Hz over the window
  double settling_time = 0.0;   ///< s after the step until |f - f1| stays within settle_band (t_end - t_step if never)
  bool settled = false;         ///< false if |f - f1| was outside the band at the end
  int window_periods = 0;       ///< periods of f1 in the analysis window
  std::uint32_t samples = 0;
};

/// Time traces of a run (one entry per sample), for plots like thesis Fig 4.10.
struct FllBenchTrace {
  std::vector<double> t;                ///< s
  std::vector<double> input;            ///< the distorted input, p.u.
  std::vector<double> alpha, beta;      ///< in-phase and quadrature outputs, p.u.
  std::vector<double> frequency;        ///< estimated frequency, Hz
  std::vector<double> input_frequency;  ///< frequency of the input's fundamental, Hz
};

/// throws std::invalid_argument for an inconsistent config (window shorter than one period, ...);
/// fills `trace` when given.
FllBenchResult run_fll_bench(const FllBenchConfig& config, FllBenchTrace* trace = nullptr);

/// The three cases of Table 4.3 (1: harmonics 5/7/11 at 0.2/0.15/0.1, 2: DC 0.1, 3: both),
/// in the sine form: fundamental and harmonics all sin(h theta), the thesis' phases
/// left unstated (docs/estimators.md explains the choice).
FllBenchConfig table43_case(int case_number, FllBenchConfig::Estimator estimator);

/// Thesis values of Table 4.3 for one case and estimator (percent, Hz).
struct Table43Reference {
  double alpha_thd, alpha_dc, beta_thd, beta_dc, ripple;
};
Table43Reference table43_reference(int case_number, FllBenchConfig::Estimator estimator);

}  // namespace drivebench::core
