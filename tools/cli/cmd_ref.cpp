// drivebench ref speed RPM [--ramp RPM/s]: an operator's speed reference for a
// running bench, lockstep or real time. It is a parameter request to the
// scenario player (loadgen.speed_ramp, then loadgen.speed_reference, in SI
// units), answered like `param set`: accepted, or refused with the reason. From
// the next step on the player ramps the reference in simulated time towards
// the set-point and holds it (its speed profile is no longer played; the load
// still is), so the player stays the one writer of <drive>/reference and a
// lockstep run keeps one reference per step, recorded without gaps
// (dds/operator.hpp). The bench therefore needs its scenario player (the
// default component set of `drivebench run` has it).
#include <chrono>
#include <cmath>
#include <cstdio>

#include "command.hpp"
#include "drivebench/core/types.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/operator.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace drivebench::cli {
namespace {

struct RefOptions {
  double speed_rpm = 0.0;
  double ramp = 0.0;         ///< rpm/s; 0 = step
  double timeout = 5.0;      ///< s to wait for each answer
  int domain = dds::default_domain();
  std::string drive = "drive0";
  std::string qos;
};

int ref_speed(const RefOptions& o) {
  if (!std::isfinite(o.speed_rpm)) throw CommandFailure(2, "ref speed: the speed must be a number of rpm");
  if (!(o.ramp >= 0.0)) throw CommandFailure(2, "--ramp must be >= 0 rpm/s");
  if (!(o.timeout > 0.0)) throw CommandFailure(2, "--timeout must be > 0 s");
  dds::Participant p(dds::tool_participant(o.drive + "/ref", o.domain, dds::find_qos_file(o.qos), "operator"));
  dds::ParameterClient client(p, o.drive);
  const auto a = dds::request_speed(client, core::rpm_to_rad_s(o.speed_rpm), core::rpm_to_rad_s(o.ramp),
                                    std::chrono::milliseconds(static_cast<long>(o.timeout * 1000)));
  using Outcome = dds::ParameterAnswer::Outcome;
  if (a.outcome == Outcome::Accepted) {
    std::printf("ref: speed %.10g rpm (%.10g rad/s)%s: accepted by the scenario player\n", o.speed_rpm, core::rpm_to_rad_s(o.speed_rpm),
                o.ramp > 0 ? (", ramp " + std::to_string(o.ramp) + " rpm/s").c_str() : "");
    return 0;
  }
  if (a.outcome == Outcome::Refused) {
    std::fprintf(stderr, "ref: speed %.10g rpm refused: %s\n", o.speed_rpm, a.reason.c_str());
    return 2;
  }
  std::fprintf(stderr, "ref: no answer from the scenario player ('%s' on %s) within %.1f s (is a bench with loadgen running on domain %d?)\n",
               dds::kReferenceNode, client.request_topic().c_str(), o.timeout, o.domain);
  return 4;
}

const bool registered = register_command(
    {"ref", "set the operator's speed reference of a running bench (through the scenario player)", [](CLI::App& app) {
       auto o = std::make_shared<RefOptions>();
       app.require_subcommand(1);
       auto* s = app.add_subcommand("speed", "speed reference in rpm (sent in rad/s), optionally ramped in simulated time");
       s->add_option("rpm", o->speed_rpm, "target mechanical speed, rpm")->required();
       s->add_option("--ramp", o->ramp, "ramp rate towards the target, rpm/s of simulated time (default: step)")->check(CLI::NonNegativeNumber);
       s->add_option("--timeout", o->timeout, "s to wait for the scenario player's answer (default 5)");
       s->add_option("--domain", o->domain, "DDS domain (default $DRIVEBENCH_DOMAIN or 0)");
       s->add_option("--drive", o->drive, "drive instance (default drive0)");
       s->add_option("--qos", o->qos, "QoS profile file (default config/qos/drivebench.xml)");
       s->callback([o] {
         const int rc = ref_speed(*o);
         if (rc != 0) throw CommandFailure(rc, "");
       });
     }});

}  // namespace
}  // namespace drivebench::cli
