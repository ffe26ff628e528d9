#pragma once
// The ping-pong of `drivebench bench`: two processes, one round trip per
// sample (Measurements out, InverterCommand back with the same seq). It is the
// reference the lockstep loop is compared with, and the prototype on which the
// lockstep protocol was chosen (docs/performance.md): reliable keep-all
// against best effort with an application-level resend, and three ways to
// receive (Reader::wait, a WaitSet, listener callbacks).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "drivebench/config/config.hpp"

namespace drivebench::cli {

enum class Receive { Wait, WaitSet, Listener };
const char* receive_name(Receive r);
/// "wait", "waitset" or "listener"; throws std::invalid_argument otherwise.
Receive parse_receive(const std::string& name);

struct PingPongSpec {
  config::ScenarioConfig scenario;  ///< domain, drive, QoS (its mode picks the loop profile)
  int samples = 3000;
  Receive receive = Receive::Wait;
  /// Best effort: the ping writes sample k again when no answer came within
  /// `resend_after` (the pong answers every copy; stale answers are dropped).
  bool resend = false;
  std::chrono::microseconds resend_after{2000};
  /// Arguments that start the pong process (this binary, `bench --pong ...`).
  std::vector<std::string> pong_argv;
};

struct PingPongResult {
  double p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  int samples = 0;              ///< round trips completed
  std::uint64_t resends = 0;    ///< samples written again (resend protocol)
};

/// Starts the pong, measures `spec.samples` round trips, stops the pong.
/// Throws CommandFailure when the peers do not match or the pong fails.
PingPongResult ping_pong(const PingPongSpec& spec);

/// The pong side (`bench --pong`): answers every Measurements sample with an
/// InverterCommand of the same header until the ping says stop; exit code.
int pong_main(const config::ScenarioConfig& s, Receive receive);

/// p-quantile (0..1) by rank, 0 for an empty set.
double percentile(std::vector<double> v, double p);

}  // namespace drivebench::cli
