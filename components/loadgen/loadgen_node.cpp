// drivebench-loadgen: the scenario player. For every measurement k it
// publishes the load (brake) torque demand -- or, in dynamometer mode, the
// shaft speed demand -- and the speed reference of step k. In real time a
// plant silent for --peer-timeout ends it with exit code 5 (docs/faults.md).
// Operator speed references (`drivebench ref speed`, the dashboard) arrive as
// parameter requests loadgen.speed_reference / speed_ramp and take the speed
// reference over from the next step, in lockstep and real time alike
// (dds/operator.hpp): this stays the one writer of <drive>/reference.
#include <spdlog/spdlog.h>

#include <cmath>

#include "drivebench/core/operator_reference.hpp"
#include "drivebench/dds/operator.hpp"

#include "loadgen_node.hpp"

using namespace drivebench;
using namespace drivebench::dds;
using namespace std::chrono_literals;

namespace drivebench::nodes {

int run_loadgen(const config::ScenarioConfig& s, const NodeArgs& args) {
  core::ScenarioPlayer player(s.player);
  core::OperatorSpeedReference op;
  const double dt = s.control_period;
  const bool lockstep = s.mode == config::TimingMode::Lockstep;
  Participant p(participant_options(s, "loadgen"));
  StatusReporter status(p, s, "loadgen");
  PeerWatch peers(p, s);
  auto meas_r = p.reader<msg::Measurements>(topic_name<msg::Measurements>(s.drive), TopicClass::Loop);
  auto load_w = p.writer<msg::LoadCommand>(topic_name<msg::LoadCommand>(s.drive), TopicClass::Loop);
  auto ref_w = p.writer<msg::Reference>(topic_name<msg::Reference>(s.drive), TopicClass::Loop);
  ParameterServer params(p, s, "loadgen");
  status.publish(msg::ComponentState::STARTING);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(args.ready_timeout * 1000));
  if (!wait_matched({writer_match(load_w, peers), writer_match(ref_w, peers), reader_match(meas_r)}, timeout)) {
    spdlog::error("topics not matched within {} s", args.ready_timeout);
    return kExitTimeout;
  }
  status.publish(msg::ComponentState::READY);

  MeasurementFollower follow(p, meas_r, peers, status, follow_mode(lockstep, args));
  // Real time: a plant silent for --peer-timeout is lost; the load generator
  // stops publishing, reports it and exits with code 5 (as controller and estimator).
  if (!lockstep) follow.lose_plant_after(args.peer_timeout_ms());
  MeasurementFollower::Loop loop;
  loop.step = [&](msg::Measurements& m) {
    const std::uint64_t k = m.header().seq();
    // Between two steps, like every runtime parameter: the step that first
    // carries the operator's reference is the one after the request arrived.
    params.poll(
        [&](const std::string& name, double value) {
          core::ParameterResult r;
          const double limit = s.plant.protection.max_speed;
          if (name == kSpeedReferenceParameter) {
            if (!std::isfinite(value) || std::fabs(value) > limit) {
              r.reason = "speed_reference must be within +-" + std::to_string(limit) + " rad/s (plant.protection.max_speed_rpm)";
            } else {
              op.set_speed(value);
              r.accepted = true;
            }
            r.value = op.speed();
          } else if (name == kSpeedRampParameter) {
            if (!std::isfinite(value) || value < 0.0) {
              r.reason = "speed_ramp must be >= 0 rad/s^2 (0: a step)";
            } else {
              op.set_ramp(value);
              r.accepted = true;
            }
            r.value = op.next_ramp();
          } else {
            r.reason = "unknown parameter '" + name + "' (the scenario player takes: speed_reference, speed_ramp)";
          }
          return r;
        },
        [&] {
          return std::vector<std::pair<std::string, double>>{{kSpeedReferenceParameter, op.speed()},
                                                             {kSpeedRampParameter, op.next_ramp()}};
        });
    const auto out = player.step({m.header().sim_time(), m.encoder_speed()}, dt);
    auto l = load_to_msg(out.load_torque, make_header(k, k, m.header().sim_time()), out.load_speed);
    auto r = reference_to_msg(op.step(out.speed_reference, dt), make_header(k, k, m.header().sim_time()));
    r.header().publish_time_ns(monotonic_ns());
    ref_w.write(r);
    l.header().publish_time_ns(monotonic_ns());
    load_w.write(l);
    return true;
  };
  const bool ok = follow.run(loop);  // false: a lockstep measurement was lost (FATAL 27)
  if (follow.plant_lost()) {
    const int code = follow.report_plant_lost("stopped publishing load and reference");
    follow.finish("loadgen", false, [&] {
      load_w.wait_for_acknowledgments(1s);
      ref_w.wait_for_acknowledgments(1s);
    });
    return code;
  }
  follow.finish("loadgen", ok, [&] {
    load_w.wait_for_acknowledgments(5s);
    ref_w.wait_for_acknowledgments(5s);
  });
  return ok ? kExitOk : kExitTimeout;
}

}  // namespace drivebench::nodes
