// drivebench ref speed RPM: an operator's speed reference for a REAL-TIME
// bench. It publishes Reference samples on <drive>/reference at --rate Hz with
// the real-time loop profile (loop.writer: best effort, keep-last 1); the
// real-time controller takes the newest reference, whoever wrote it.
//
// Not for lockstep runs: there the controller consumes the scenario player's
// reference of step k-1 by seq, so a second writer would corrupt the step
// order. The best-effort writer cannot even match the reliable lockstep
// readers, and `ref` says so when nothing matched. Run the bench without the
// scenario player, or its reference fights this one, e.g.
//   drivebench run --scenario S.yaml --mode realtime --components plant,estimator,controller,logger
//   drivebench ref speed 1200 --ramp 300
#include <time.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/operator.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace drivebench::cli {
namespace {

using namespace std::chrono_literals;


constexpr double kRpmToRadS = 2.0 * M_PI / 60.0;

struct RefOptions {
  double speed_rpm = 0.0;
  double from_rpm = 0.0;     ///< start of the ramp
  double ramp = 0.0;         ///< rpm/s; 0 = step
  double torque = 0.0;       ///< N m, for torque-mode strategies
  double flux = 0.0;         ///< Wb, 0 = controller default
  double duration = 0.0;     ///< s; 0 = until Ctrl-C
  double rate = 1000.0;      ///< samples per second
  double match_wait = 2.0;   ///< s to wait for a reader before publishing
  int domain = dds::default_domain();
  std::string drive = "drive0";
  std::string qos;
};

void ref_speed(const RefOptions& o) {
  if (o.rate <= 0.0) throw CommandFailure(2, "--rate must be > 0 Hz");
  if (o.ramp < 0.0) throw CommandFailure(2, "--ramp must be >= 0 rpm/s");
  dds::register_type_objects();
  auto popts = dds::tool_participant(o.drive + "/ref", o.domain, dds::find_qos_file(o.qos), "operator");
  dds::use_operator_reference_qos(popts);  // real-time profile: never blocks, never matches lockstep readers
  dds::Participant p(popts);
  dds::ReferenceWriter w(p, o.drive);
  dds::wait_matched({{[&w] { return w.matched(); }, 1}}, std::chrono::milliseconds(static_cast<long>(o.match_wait * 1000)));
  if (w.matched() == 0)
    std::fprintf(stderr, "ref: no reader of %s matched yet on domain %d (a real-time bench must be running; lockstep readers never match)\n",
                 w.topic_name().c_str(), o.domain);
  std::printf("ref: %s speed %.1f rpm (%.6g rad/s)%s, %d reader(s)\n", w.topic_name().c_str(), o.speed_rpm, o.speed_rpm * kRpmToRadS,
              o.ramp > 0 ? (" ramp " + std::to_string(o.ramp) + " rpm/s from " + std::to_string(o.from_rpm) + " rpm").c_str() : "", w.matched());
  std::fflush(stdout);
  dds::install_stop_handlers();

  const long period_ns = static_cast<long>(1e9 / o.rate);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t k = 0;
  for (; !dds::stop_requested(); ++k) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.duration > 0 && t >= o.duration) break;
    // seq counts this writer's samples; sim_time is its wall time since start.
    w.write(dds::ramp_speed(o.from_rpm, o.speed_rpm, o.ramp, t) * kRpmToRadS, o.torque, o.flux, k, t);
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000) { next.tv_nsec -= 1000000000; ++next.tv_sec; }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  std::printf("ref: published %llu samples, last %.1f rpm\n", static_cast<unsigned long long>(k),
              dds::ramp_speed(o.from_rpm, o.speed_rpm, o.ramp, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
}

const bool registered = register_command(
    {"ref", "publish an operator reference on <drive>/reference (real-time runs)", [](CLI::App& app) {
       auto o = std::make_shared<RefOptions>();
       app.require_subcommand(1);
       auto* s = app.add_subcommand("speed", "speed reference in rpm (published in rad/s), optionally ramped");
       s->add_option("rpm", o->speed_rpm, "target mechanical speed, rpm")->required();
       s->add_option("--ramp", o->ramp, "ramp rate towards the target, rpm/s (default: step)")->check(CLI::NonNegativeNumber);
       s->add_option("--from", o->from_rpm, "ramp start, rpm (default 0)");
       s->add_option("--torque", o->torque, "torque reference, N m (torque-mode strategies)");
       s->add_option("--flux", o->flux, "flux reference, Wb (0: controller default)");
       s->add_option("--duration", o->duration, "s to publish (default: until Ctrl-C)")->check(CLI::NonNegativeNumber);
       s->add_option("--rate", o->rate, "samples per second (default 1000)");
       s->add_option("--match-wait", o->match_wait, "s to wait for a reader before publishing");
       s->add_option("--domain", o->domain, "DDS domain (default $DRIVEBENCH_DOMAIN or 0)");
       s->add_option("--drive", o->drive, "drive instance (default drive0)");
       s->add_option("--qos", o->qos, "QoS profile file (default config/qos/drivebench.xml)");
       s->callback([o] { ref_speed(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
