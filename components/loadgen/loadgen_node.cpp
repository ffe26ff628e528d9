// drivebench-loadgen: the scenario player. For every measurement k it
// publishes the load (brake) torque demand -- or, in dynamometer mode, the
// shaft speed demand -- and the speed reference of step k. In real time a
// plant silent for --peer-timeout ends it with exit code 5 (docs/faults.md).
#include <spdlog/spdlog.h>

#include "loadgen_node.hpp"

using namespace drivebench;
using namespace drivebench::dds;
using namespace std::chrono_literals;

namespace drivebench::nodes {

int run_loadgen(const config::ScenarioConfig& s, const NodeArgs& args) {
  core::ScenarioPlayer player(s.player);
  const double dt = s.control_period;
  const bool lockstep = s.mode == config::TimingMode::Lockstep;
  Participant p(participant_options(s, "loadgen"));
  StatusReporter status(p, s, "loadgen");
  PeerWatch peers(p, s);
  auto meas_r = p.reader<msg::Measurements>(topic_name<msg::Measurements>(s.drive), TopicClass::Loop);
  auto load_w = p.writer<msg::LoadCommand>(topic_name<msg::LoadCommand>(s.drive), TopicClass::Loop);
  auto ref_w = p.writer<msg::Reference>(topic_name<msg::Reference>(s.drive), TopicClass::Loop);
  status.publish(msg::ComponentState::STARTING);
  const auto timeout = std::chrono::milliseconds(static_cast<long>(args.ready_timeout * 1000));
  if (!wait_matched({writer_match(load_w), writer_match(ref_w), reader_match(meas_r)}, timeout)) {
    spdlog::error("topics not matched within {} s", args.ready_timeout);
    return kExitTimeout;
  }
  status.publish(msg::ComponentState::READY);

  msg::Measurements m;
  MeasurementFollower follow(meas_r, peers, status, lockstep);
  // Real time: a plant silent for --peer-timeout is lost; the load generator
  // stops publishing, reports it and exits with code 5 (as controller and estimator).
  if (!lockstep) follow.lose_plant_after(args.peer_timeout_ms());
  while (follow.next(m)) {
    const std::uint64_t k = m.header().seq();
    const auto out = player.step({m.header().sim_time(), m.encoder_speed()}, dt);
    auto l = load_to_msg(out.load_torque, make_header(k, k, m.header().sim_time()), out.load_speed);
    auto r = reference_to_msg(out.speed_reference, make_header(k, k, m.header().sim_time()));
    r.header().publish_time_ns(monotonic_ns());
    ref_w.write(r);
    l.header().publish_time_ns(monotonic_ns());
    load_w.write(l);
    follow.done();
  }
  if (follow.plant_lost()) {
    const int code = follow.report_plant_lost("stopped publishing load and reference");
    follow.finish("loadgen", false, [&] {
      load_w.wait_for_acknowledgments(1s);
      ref_w.wait_for_acknowledgments(1s);
    });
    return code;
  }
  follow.finish("loadgen", true, [&] {
    load_w.wait_for_acknowledgments(5s);
    ref_w.wait_for_acknowledgments(5s);
  });
  return kExitOk;
}

}  // namespace drivebench::nodes
