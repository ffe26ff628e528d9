// drivebench-controller: the drive control strategy (V/f, DTC, FOC) with
// encoder or estimator feedback. For step k it uses measurement k, and the
// estimate and reference of step k-1 (they are computed in parallel with
// step k-1, as on a digital drive with one-step estimator latency), so the
// critical lockstep path is plant -> controller -> plant and the choice of
// samples is deterministic.
#include <spdlog/spdlog.h>

#include "controller_node.hpp"

using namespace drivebench;
using namespace drivebench::dds;
using namespace std::chrono_literals;

namespace drivebench::nodes {

int run_controller(const config::ScenarioConfig& s, const NodeArgs& args) {
  auto controller = core::make_drive_controller(s.controller, s.controller_motor);
  const double dt = s.control_period;
  const bool lockstep = s.mode == config::TimingMode::Lockstep;
  const bool use_estimate = s.feedback == config::Feedback::Estimator;
  Participant p(participant_options(s, "controller"));
  StatusReporter status(p, s, "controller");
  PeerWatch peers(p, s);
  auto meas_r = p.reader<msg::Measurements>(topic_name<msg::Measurements>(s.drive), TopicClass::Loop);
  auto est_r = p.reader<msg::Estimate>(topic_name<msg::Estimate>(s.drive), TopicClass::Loop);
  auto ref_r = p.reader<msg::Reference>(topic_name<msg::Reference>(s.drive), TopicClass::Loop);
  auto cmd_w = p.writer<msg::InverterCommand>(topic_name<msg::InverterCommand>(s.drive), TopicClass::Loop);
  ParameterServer params(p, s, "controller");
  status.publish(msg::ComponentState::STARTING);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(args.ready_timeout * 1000));
  if (!wait_matched({writer_match(cmd_w), reader_match(meas_r), reader_match(est_r), reader_match(ref_r)},
                    timeout)) {
    spdlog::error("topics not matched within {} s", args.ready_timeout);
    return kExitTimeout;
  }
  if (use_estimate && !node_present("estimator")) {
    spdlog::error("feedback is 'estimator' but no estimator runs in this deployment");
    return kExitConfig;
  }
  status.publish(msg::ComponentState::READY);

  msg::Measurements m;
  msg::Estimate e;
  msg::Reference r;
  double speed_reference = 0.0;
  core::EstimatorOutput estimate;
  int exit_code = kExitOk;
  MeasurementFollower follow(meas_r, peers, status, lockstep);
  while (follow.next(m)) {
    const std::uint64_t k = m.header().seq();
    if (lockstep) {
      if (k > 0 && use_estimate) {
        if (!est_r.take_seq(k - 1, e, args.peer_timeout_ms())) {
          status.event(msg::Severity::FATAL, 10, k, "lockstep: estimate of step " + std::to_string(k - 1) + " missing");
          exit_code = kExitTimeout;
          break;
        }
        estimate = from_msg(e);
      }
      if (k > 0 && node_present("loadgen")) {
        if (!ref_r.take_seq(k - 1, r, args.peer_timeout_ms())) {
          status.event(msg::Severity::FATAL, 11, k, "lockstep: reference of step " + std::to_string(k - 1) + " missing");
          exit_code = kExitTimeout;
          break;
        }
        speed_reference = r.speed();
      }
    } else {
      if (est_r.take_latest(e)) estimate = from_msg(e);
      if (ref_r.take_latest(r)) speed_reference = r.speed();
    }
    // Keep-all readers must be drained even when unused, or they stop acknowledging.
    if (!use_estimate) est_r.take_latest(e);
    // Operator tuning applies between two steps (ControlDesk-style).
    params.poll([&](const std::string& name, double value) { return controller->set_parameter(name, value); },
                [&] { return controller->parameters(); });
    const auto meas = from_msg(m);
    const double feedback = use_estimate ? estimate.omega_m : meas.encoder_speed;
    const auto in = controller_input(meas, speed_reference, feedback);
    const auto out = controller->step(in, dt);
    auto c = to_msg(out, in, make_header(k, k, m.header().sim_time()));
    c.header().publish_time_ns(monotonic_ns());
    cmd_w.write(c);
    follow.done();
  }
  follow.finish("controller", exit_code == kExitOk, [&] { cmd_w.wait_for_acknowledgments(5s); });
  return exit_code;
}

}  // namespace drivebench::nodes
