#pragma once
// Min/max/mean of the signals a bench user plots, over one telemetry window
// (the decimated `<drive>/telemetry` topic). Pure: the telemetry component
// feeds it the loop samples it took and publishes frame() at the window rate.
#include <array>
#include <cstdint>

#include "drivebench/core/types.hpp"

namespace drivebench::core {

/// The windowed signals, in the order of the Telemetry message's Stat fields.
enum class TelemetrySignal : int {
  SpeedReference = 0,  ///< rad/s
  SpeedMeasured,       ///< rad/s (encoder)
  SpeedEstimated,      ///< rad/s
  SpeedTrue,           ///< rad/s (emulator)
  TorqueTrue,          ///< N m
  TorqueEstimated,     ///< N m
  TorqueLoad,          ///< N m
  CurrentA,            ///< A
  CurrentMagnitude,    ///< A
  FluxMagnitude,       ///< Wb
  StatorFrequency,     ///< Hz
  Slip,                ///< per unit
  VDc,                 ///< V
  Count
};
inline constexpr int kTelemetrySignals = static_cast<int>(TelemetrySignal::Count);

/// One loop sample as the telemetry component saw it. A NaN value means the
/// signal's source delivered nothing yet (it is left out of the statistics).
struct TelemetrySample {
  std::uint64_t seq = 0;    ///< measurement seq
  double sim_time = 0.0;    ///< s
  std::array<double, kTelemetrySignals> value{};
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< stator flux, Wb
  bool inverter_enabled = false;
  std::uint32_t faults = 0;
  double& operator[](TelemetrySignal s) { return value[static_cast<std::size_t>(s)]; }
  double operator[](TelemetrySignal s) const { return value[static_cast<std::size_t>(s)]; }
};

struct SignalStats {
  double min = 0.0;
  double max = 0.0;
  double mean = 0.0;
  std::uint64_t count = 0;  ///< samples with a value (0: min/max/mean are NaN)
};

/// What one window publishes.
struct TelemetryFrame {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;
  double sim_time = 0.0;        ///< of the last sample
  std::uint64_t samples = 0;
  std::array<SignalStats, kTelemetrySignals> stats{};
  AlphaBeta psi_s = AlphaBeta::Zero();  ///< last sample's flux (locus)
  bool inverter_enabled = false;
  std::uint32_t faults = 0;
  const SignalStats& operator[](TelemetrySignal s) const { return stats[static_cast<std::size_t>(s)]; }
};

class TelemetryWindow {
 public:
  TelemetryWindow() { reset(); }
  /// Empties the window.
  void reset();
  /// Adds one sample.
  void step(const TelemetrySample& s);
  bool empty() const { return samples_ == 0; }
  std::uint64_t samples() const { return samples_; }
  /// The statistics of the samples since reset() (NaN where a signal had none).
  TelemetryFrame frame() const;

 private:
  std::uint64_t samples_ = 0;
  TelemetrySample first_{}, last_{};
  std::array<double, kTelemetrySignals> min_{}, max_{}, sum_{};
  std::array<std::uint64_t, kTelemetrySignals> count_{};
};

/// Magnitude of the measured stator current: |clarke(i_abc)| (amplitude-invariant).
inline double current_magnitude(const Abc& i_abc) { return clarke(i_abc).norm(); }

}  // namespace drivebench::core
