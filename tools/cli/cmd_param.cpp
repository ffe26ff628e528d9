// drivebench param set NODE.NAME VALUE | param list NODE | fault reset
// (controller, then plant: dds::reset_faults): operator commands over the parameter topic (ControlDesk-style tuning). Each
// request is answered by the node on parameter_acks: accepted (with the value
// now in force) or refused with the reason.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "command.hpp"
#include "drivebench/core/feedback_switch.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/operator.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace drivebench::cli {
namespace {

using namespace std::chrono_literals;

struct ParamOptions {
  std::string target;   ///< NODE.NAME (set) or NODE (list)
  std::string value;    ///< a number, or a word where the parameter names its values (controller.feedback)
  double timeout = 5.0; ///< s to wait for the answer
  int domain = dds::default_domain();
  std::string drive = "drive0";
  std::string qos;
  std::string run;      ///< run id to name (default: the drive's current run, from the plant's status)
};

/// Prints one answer; returns the process exit code (0 accepted, 2 refused, 4 no answer).
int report(const ParamOptions& o, const dds::ParameterClient& client, const std::string& node, const std::string& name, double value,
           const dds::ParameterAnswer& a) {
  using Outcome = dds::ParameterAnswer::Outcome;
  if (a.outcome == Outcome::Accepted && name == "*") {
    std::printf("%s: %s\n", node.c_str(), a.reason.c_str());
    return 0;
  }
  const bool feedback = node == "controller" && name == "feedback";
  auto shown = [&](double v) {
    char buf[64];
    if (feedback && (v == 0.0 || v == 1.0))
      std::snprintf(buf, sizeof buf, "%s", core::feedback_name(static_cast<core::SpeedFeedback>(static_cast<int>(v))));
    else
      std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  if (a.outcome == Outcome::Accepted) {
    std::printf("%s.%s = %s: accepted\n", node.c_str(), name.c_str(), shown(a.value).c_str());
    return 0;
  }
  if (a.outcome == Outcome::Refused) {
    std::fprintf(stderr, "%s.%s = %s: refused: %s (value in force: %s)\n", node.c_str(), name.c_str(), shown(value).c_str(), a.reason.c_str(),
                 shown(a.value).c_str());
    return 2;
  }
  std::fprintf(stderr, "no answer from '%s' on %s within %.1f s (is it running on domain %d? %s)\n", node.c_str(),
               client.request_topic().c_str(), o.timeout, o.domain, client.matching().c_str());
  return 4;
}

dds::Participant operator_participant(const ParamOptions& o) {
  return dds::Participant(dds::tool_participant(o.drive + "/param", o.domain, dds::find_qos_file(o.qos), "operator"));
}
std::chrono::milliseconds timeout_of(const ParamOptions& o) { return std::chrono::milliseconds(static_cast<long>(o.timeout * 1000)); }

/// --run, when given, names the run the requests are for.
void name_run(const ParamOptions& o, dds::ParameterClient& client) {
  if (o.run.empty()) return;
  const auto id = dds::parse_run_id(o.run);
  if (!id) throw CommandFailure(2, "--run: '" + o.run + "' is not a run id (1 to 16 hex digits, not 0)");
  client.name_run(*id);
}

/// Sends one request and waits for its answer; returns the process exit code.
int request(const ParamOptions& o, const std::string& node, const std::string& name, double value) {
  auto p = operator_participant(o);
  dds::ParameterClient client(p, o.drive);
  name_run(o, client);
  return report(o, client, node, name, value, client.request(node, name, value, timeout_of(o)));
}

/// The number sent for `word`: controller.feedback takes encoder (0) | estimator (1), the rest numbers.
double parameter_value(const std::string& node, const std::string& name, const std::string& word) {
  if (node == "controller" && name == "feedback") {
    if (const auto f = core::parse_speed_feedback(word)) return static_cast<double>(*f);
    throw CommandFailure(2, "param set: controller.feedback takes encoder or estimator (got '" + word + "')");
  }
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != word.size()) throw CommandFailure(2, "param set: value '" + word + "' is not a number");
  return v;
}

void common(CLI::App& app, ParamOptions& o) {
  app.add_option("--domain", o.domain, "DDS domain");
  app.add_option("--drive", o.drive, "drive instance");
  app.add_option("--timeout", o.timeout, "seconds to wait for the answer");
  app.add_option("--qos", o.qos, "QoS profiles file");
  app.add_option("--run", o.run, "run id the request is for (default: the drive's current run, from the plant's status)");
}

const bool registered_param = register_command({"param", "change or list runtime parameters of a running component", [](CLI::App& app) {
  app.require_subcommand(1);
  auto set = app.add_subcommand("set", "param set NODE.NAME VALUE (e.g. controller.kp 2.0)");
  auto o = std::make_shared<ParamOptions>();
  set->add_option("target", o->target, "NODE.NAME")->required();
  set->add_option("value", o->value, "new value (SI units; controller.feedback: encoder | estimator)")->required();
  common(*set, *o);
  set->callback([o] {
    const auto dot = o->target.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == o->target.size())
      throw CommandFailure(2, "param set: '" + o->target + "' is not NODE.NAME (e.g. controller.kp)");
    const std::string node = o->target.substr(0, dot), name = o->target.substr(dot + 1);
    const int rc = request(*o, node, name, parameter_value(node, name, o->value));
    if (rc != 0) throw CommandFailure(rc, "");
  });
  auto list = app.add_subcommand("list", "param list NODE: the tunables of a running component and their values");
  auto l = std::make_shared<ParamOptions>();
  list->add_option("node", l->target, "component (controller, plant)")->required();
  common(*list, *l);
  list->callback([l] {
    const int rc = request(*l, l->target, "*", 0.0);
    if (rc != 0) throw CommandFailure(rc, "");
  });
}});

const bool registered_fault = register_command({"fault", "fault reset: clear the drive's latched faults (controller and plant)", [](CLI::App& app) {
  app.require_subcommand(1);
  auto reset = app.add_subcommand("reset", "clear the controller's latch, then the plant's trip; the inverter runs again when the controller commands enable");
  auto o = std::make_shared<ParamOptions>();
  common(*reset, *o);
  reset->callback([o] {
    auto p = operator_participant(*o);
    dds::ParameterClient client(p, o->drive);
    name_run(*o, client);
    // One answer line per node; the first refusal or silence ends the reset (dds::reset_faults).
    int rc = 0;
    for (const auto& [node, a] : dds::reset_faults(client, timeout_of(*o)).answers) rc = report(*o, client, node, "fault_reset", 1.0, a);
    if (rc != 0) throw CommandFailure(rc, "");
  });
}});

}  // namespace
}  // namespace drivebench::cli
