// drivebench-loadgen: the scenario player. For every measurement k it
// publishes the load (brake) torque demand and the speed reference of step k.
#include <spdlog/spdlog.h>

#include "drivebench/dds/node_runtime.hpp"

using namespace drivebench;
using namespace drivebench::dds;
using namespace std::chrono_literals;

namespace {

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
  if (!wait_matched({writer_match(load_w), writer_match(ref_w), reader_match(meas_r, "plant")}, timeout)) {
    spdlog::error("topics not matched within {} s", args.ready_timeout);
    return kExitTimeout;
  }
  status.publish(msg::ComponentState::READY);

  msg::Measurements m;
  std::uint64_t k = 0, processed = 0;
  std::optional<std::uint64_t> final_seq;
  while (!stop_requested()) {
    const bool got = lockstep ? meas_r.take_seq(k, m, 200ms) : (meas_r.wait(200ms) && meas_r.take_latest(m));
    if (!got) {
      if (!final_seq) final_seq = peers.plant_finished();
      if (final_seq && (processed == 0 || k > *final_seq)) break;
      continue;
    }
    k = m.header().seq();
    const auto out = player.step({m.header().sim_time(), m.encoder_speed()}, dt);
    auto l = load_to_msg(out.load_torque, make_header(k, k, m.header().sim_time()));
    auto r = reference_to_msg(out.speed_reference, make_header(k, k, m.header().sim_time()));
    r.header().publish_time_ns(monotonic_ns());
    ref_w.write(r);
    l.header().publish_time_ns(monotonic_ns());
    load_w.write(l);
    ++processed;
    if (processed == 1) status.publish(msg::ComponentState::RUNNING, k, processed);
    ++k;
    if (final_seq && k > *final_seq) break;
    if ((processed & 0x3FF) == 0 && !final_seq) final_seq = peers.plant_finished();
  }
  load_w.wait_for_acknowledgments(5s);
  ref_w.wait_for_acknowledgments(5s);
  status.publish(msg::ComponentState::FINISHED, k == 0 ? 0 : k - 1, processed);
  std::printf("loadgen: steps=%llu\n", static_cast<unsigned long long>(processed));
  status.drain(3s);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return run_node("loadgen", "drivebench-loadgen: speed reference and load torque of the scenario", argc, argv, run_loadgen);
}
