// drivebench inject command KIND: a fault-injection (debug) tool for
// REAL-TIME benches. It follows <drive>/measurements (monitor profile: it can
// never slow the loop) and, for each of the next --count measurements k,
// writes one garbage InverterCommand on <drive>/inverter_command with the
// real-time loop profile, each asking to drive the inverter (enable = 1):
//   nan_duty                 duty (NaN, 0.5, 0.5), seq k
//   invalid_switching_state  switching kind, states (2, 0, 1), seq k
//   stale_seq                a valid full-on duty, seq k - --offset (the past)
//   future_seq               a valid full-on duty, seq k + --offset (the far future)
//   well_formed              a valid full-on duty, seq k (what a controller would send)
// The plant must reject and count each (docs/faults.md); the integration test
// tests/integration/test_faults_garbage.cpp uses it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace drivebench::cli {
namespace {

using namespace std::chrono_literals;

struct InjectOptions {
  std::string kind;
  int count = 10;
  std::uint64_t offset = 1000000;
  double timeout = 10.0;  ///< s without a measurement before giving up
  int domain = dds::default_domain();
  std::string drive = "drive0";
  std::string qos;
};

msg::InverterCommand garbage(const std::string& kind, std::uint64_t k, std::uint64_t offset, double t) {
  msg::InverterCommand c;
  std::uint64_t seq = k;
  if (kind == "stale_seq") seq = k >= offset ? k - offset : 0;
  if (kind == "future_seq") seq = k + offset;
  c.header(dds::make_header(seq, seq, t));
  c.enable(true);
  c.kind(0);
  c.duty({1.0, 0.0, 0.0});  // valid but violent: a DC vector at full voltage, were it applied
  if (kind == "nan_duty") c.duty({std::numeric_limits<double>::quiet_NaN(), 0.5, 0.5});
  if (kind == "invalid_switching_state") {
    c.kind(1);
    c.switches({2, 0, 1});
  }
  c.header().publish_time_ns(dds::monotonic_ns());
  return c;
}

void inject(const InjectOptions& o) {
  auto popts = dds::tool_participant(o.drive + "/inject", o.domain, dds::find_qos_file(o.qos), "operator");
  popts.qos.loop_writer = "loop.writer";     // real time: best effort, never blocks
  popts.qos.loop_reader = popts.qos.monitor_reader;
  dds::Participant p(popts);
  auto meas = p.reader<msg::Measurements>(dds::topic_name<msg::Measurements>(o.drive), dds::TopicClass::Monitor);
  auto cmd = p.writer<msg::InverterCommand>(dds::topic_name<msg::InverterCommand>(o.drive), dds::TopicClass::Loop);
  dds::install_stop_handlers();
  const auto wait = std::chrono::milliseconds(static_cast<long>(o.timeout * 1000));
  if (!dds::wait_matched({{[&] { return meas.matched(); }, 1}, {[&] { return cmd.matched(); }, 1}}, wait))
    throw CommandFailure(4, "inject: no plant measurements / command reader matched on domain " + std::to_string(o.domain) + " within " +
                                std::to_string(o.timeout) + " s");
  msg::Measurements m;
  int sent = 0;
  std::uint64_t last = std::numeric_limits<std::uint64_t>::max();
  while (sent < o.count && !dds::stop_requested()) {
    if (!meas.wait(wait) || !meas.take_latest(m)) throw CommandFailure(4, "inject: no measurement within " + std::to_string(o.timeout) + " s");
    const std::uint64_t k = m.header().seq();
    if (k == last) continue;
    last = k;
    cmd.write(garbage(o.kind, k, o.offset, m.header().sim_time()));
    ++sent;
  }
  std::printf("inject: %d %s command(s) written on %s, from step %llu\n", sent, o.kind.c_str(), cmd.topic_name().c_str(),
              static_cast<unsigned long long>(last));
}

const bool registered = register_command(
    {"inject", "fault injection (debug): write garbage inverter commands to a real-time bench", [](CLI::App& app) {
       auto o = std::make_shared<InjectOptions>();
       app.require_subcommand(1);
       auto* c = app.add_subcommand("command", "one garbage InverterCommand per measurement, --count times");
       c->add_option("kind", o->kind, "nan_duty | invalid_switching_state | stale_seq | future_seq | well_formed")
           ->required()
           ->check(CLI::IsMember({"nan_duty", "invalid_switching_state", "stale_seq", "future_seq", "well_formed"}));
       c->add_option("--count", o->count, "commands to write (default 10)")->check(CLI::PositiveNumber);
       c->add_option("--offset", o->offset, "steps into the past / future for stale_seq / future_seq (default 1000000)");
       c->add_option("--timeout", o->timeout, "s to wait for the bench (exit 4)");
       c->add_option("--domain", o->domain, "DDS domain (default $DRIVEBENCH_DOMAIN or 0)");
       c->add_option("--drive", o->drive, "drive instance (default drive0)");
       c->add_option("--qos", o->qos, "QoS profile file (default config/qos/drivebench.xml)");
       c->callback([o] { inject(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
