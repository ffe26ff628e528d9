// drivebench-telemetry: the decimated view of a drive for monitors. The loop
// topics run at 10 kHz and Fast DDS 2.9 ignores TIME_BASED_FILTER, so a
// dashboard must never subscribe to them, least of all across a network. This
// component runs on the drive host, takes the newest loop samples at
// --sample-hz with the monitor.reader profile and publishes one Telemetry
// sample (min/max/mean of each signal) per --rate-hz window.
#include "telemetry_node.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <cstdio>
#include <string>

using namespace drivebench;
using namespace drivebench::dds;
using namespace std::chrono_literals;

namespace drivebench::nodes {

namespace {

/// The scenario's `telemetry:` values with the command-line overrides applied.
config::TelemetryConfig effective_options(const config::ScenarioConfig& s, const TelemetryOptions& o) {
  config::TelemetryConfig t = s.telemetry;
  if (o.rate_hz) t.rate_hz = *o.rate_hz;
  if (o.sample_hz) t.sample_hz = *o.sample_hz;
  // Name what the user gave: the option if set on the command line, else the scenario key.
  const std::string rate = o.rate_hz ? "--rate-hz" : s.file + ": telemetry.rate_hz";
  const std::string sample = o.sample_hz ? "--sample-hz" : s.file + ": telemetry.sample_hz";
  const std::string why = config::check_telemetry(t, rate, sample);
  if (!why.empty()) throw config::ConfigError(why);
  return t;
}

void advance(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000) {
    t.tv_nsec -= 1000000000;
    ++t.tv_sec;
  }
}

}  // namespace

int run_telemetry(const config::ScenarioConfig& s, const NodeArgs& args, const TelemetryOptions& opts) {
  const config::TelemetryConfig o = effective_options(s, opts);
  spdlog::info("telemetry: {} Hz windows, {} Hz sampling", o.rate_hz, o.sample_hz);
  Participant p(participant_options(s, "telemetry"));
  StatusReporter status(p, s, "telemetry");
  PeerWatch peers(p, s);
  // Monitor profile on every loop topic: best effort, keep-last 1, matches
  // reliable lockstep writers and best-effort real-time writers alike.
  auto meas_r = p.reader<msg::Measurements>(topic_name<msg::Measurements>(s.drive), TopicClass::Monitor);
  auto truth_r = p.reader<msg::PlantTruth>(topic_name<msg::PlantTruth>(s.drive), TopicClass::Monitor);
  auto est_r = p.reader<msg::Estimate>(topic_name<msg::Estimate>(s.drive), TopicClass::Monitor);
  auto cmd_r = p.reader<msg::InverterCommand>(topic_name<msg::InverterCommand>(s.drive), TopicClass::Monitor);
  auto tel_w = p.writer<msg::Telemetry>(topic_name<msg::Telemetry>(s.drive), TopicClass::Event);
  status.publish(msg::ComponentState::READY);
  (void)args;

  msg::Measurements m;
  msg::PlantTruth truth;
  msg::Estimate est;
  msg::InverterCommand cmd;
  bool have_m = false, have_truth = false, have_est = false, have_cmd = false;
  std::uint64_t last_seq = 0, window_index = 0, steps = 0;
  core::TelemetryWindow window;

  const long sample_ns = static_cast<long>(1e9 / o.sample_hz);
  const auto window_period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  auto window_end = std::chrono::steady_clock::now() + window_period;
  auto next_status_poll = std::chrono::steady_clock::now();
  bool running = false;
  std::optional<std::uint64_t> final_seq;
  while (!stop_requested()) {
    advance(next, sample_ns);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    have_truth = truth_r.take_latest(truth) || have_truth;
    have_est = est_r.take_latest(est) || have_est;
    have_cmd = cmd_r.take_latest(cmd) || have_cmd;
    if (meas_r.take_latest(m) && (!have_m || m.header().seq() != last_seq)) {
      have_m = true;
      last_seq = m.header().seq();
      window.step(telemetry_sample(m, have_truth ? &truth : nullptr, have_est ? &est : nullptr, have_cmd ? &cmd : nullptr));
      ++steps;
      if (!running) {
        status.publish(msg::ComponentState::RUNNING, last_seq, steps);
        running = true;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= window_end) {
      if (!window.empty()) {
        auto t = to_msg(window.frame(), window_index++);
        t.publish_time_ns(monotonic_ns());
        tel_w.write(t);
        window.reset();
      }
      window_end += window_period;
      if (window_end < now) window_end = now + window_period;  // a stalled process does not publish a burst
    }
    if (now >= next_status_poll) {
      next_status_poll = now + 100ms;
      if (!final_seq) final_seq = peers.plant_finished();
      // Done once the plant finished and its last step was seen (or nothing new comes).
      if (final_seq && (last_seq >= *final_seq || !have_m)) break;
    }
  }
  if (!window.empty()) {
    auto t = to_msg(window.frame(), window_index++);
    t.publish_time_ns(monotonic_ns());
    tel_w.write(t);
  }
  tel_w.wait_for_acknowledgments(2s);
  status.publish(msg::ComponentState::FINISHED, last_seq, steps);
  std::printf("telemetry: windows=%llu samples=%llu\n", static_cast<unsigned long long>(window_index), static_cast<unsigned long long>(steps));
  status.drain(3s);
  return kExitOk;
}

}  // namespace drivebench::nodes
