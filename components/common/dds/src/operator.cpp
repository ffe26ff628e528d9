#include "drivebench/dds/operator.hpp"

#include <algorithm>
#include <random>
#include <thread>

#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::dds {

using namespace std::chrono_literals;

ParameterClient::ParameterClient(Participant& p, const std::string& drive)
    : p_(p),
      w_(p.writer<msg::ParameterRequest>(topic_name<msg::ParameterRequest>(drive), TopicClass::Request)),
      r_(p.reader<msg::ParameterAck>(topic_name<msg::ParameterAck>(drive), TopicClass::Event)),
      status_(p.reader<msg::Status>(topic_name<msg::Status>(drive), TopicClass::State)) {}

bool RunTracker::update(const msg::Status& st) {
  if (st.node().to_string() != "plant" || st.run_id() == 0) return false;
  const auto state = st.state();
  const bool end = state == msg::ComponentState::FINISHED || state == msg::ComponentState::FAULT || state == msg::ComponentState::STOPPED;
  if (st.run_id() == run_) {
    ended_ = ended_ || end;
    return false;
  }
  if (run_ != 0 && !ended_ && state != msg::ComponentState::RUNNING) return false;
  run_ = st.run_id();
  ended_ = end;
  return true;
}

std::uint64_t ParameterClient::current_run() {
  msg::Status st;
  while (status_.take(st)) run_.update(st);
  return run_.current();
}

ParameterAnswer ParameterClient::request(const std::string& node, const std::string& name, double value, std::chrono::milliseconds timeout,
                                         const std::function<bool()>& stop) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  wait_matched({{[this] { return w_.matched(); }, 1}, {[this] { return r_.matched(); }, 1}}, timeout);
  // The plant's status (transient-local) arrives with the match; without one
  // there is no run to address.
  if (named_run_ == 0)
    wait_matched({{[this] { return current_run() != 0 ? 1 : 0; }, 1}}, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
  const std::uint64_t id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
  msg::ParameterRequest req;
  req.request_id(id);
  req.run_id(named_run_ != 0 ? named_run_ : current_run());
  req.node(node);
  req.name(name);
  req.value(value);
  msg::ParameterAck ack;
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline && !(stop && stop())) {
    if (std::chrono::steady_clock::now() >= next_send) {
      if (req.run_id() == 0 && named_run_ == 0) req.run_id(current_run());
      w_.write(req);
      next_send += 500ms;
    }
    if (!r_.wait(100ms)) continue;
    while (r_.take(ack)) {
      if (ack.request_id() != id) continue;
      ParameterAnswer a;
      a.outcome = ack.accepted() || name == "*" ? ParameterAnswer::Outcome::Accepted : ParameterAnswer::Outcome::Refused;
      a.value = ack.value();
      a.reason = ack.reason();
      return a;
    }
  }
  return {};
}

std::string ParameterClient::matching() const {
  return std::to_string(p_.discovered_participants()) + " participants discovered (" + std::to_string(p_.present_participants()) +
         " still there), requests matched " + std::to_string(w_.matched()) + " readers, answers matched " + std::to_string(r_.matched_writers()) + " writers, " + (named_run_ != 0 || run_.current() != 0 ? "run " + run_id_text(named_run_ != 0 ? named_run_ : run_.current()) : std::string("run not known yet"));
}

bool FaultResetAnswer::accepted() const {
  return !answers.empty() && std::all_of(answers.begin(), answers.end(), [](const NodeAnswer& a) { return a.answer.outcome == ParameterAnswer::Outcome::Accepted; });
}

std::string FaultResetAnswer::summary() const {
  std::string out;
  for (const auto& [node, a] : answers) {
    out += (out.empty() ? "" : "; ") + node + ": ";
    if (a.outcome == ParameterAnswer::Outcome::Accepted) out += "accepted";
    else if (a.outcome == ParameterAnswer::Outcome::Refused) out += "refused: " + a.reason;
    else out += "no answer (is it running?)";
  }
  return out;
}

FaultResetAnswer reset_faults(ParameterClient& client, std::chrono::milliseconds timeout_per_node, const std::function<bool()>& stop) {
  FaultResetAnswer r;
  // The controller first: with its latch cleared it holds the strategy at rest
  // while the plant still reports its trip, and starts from rest once that clears.
  for (const char* node : {"controller", "plant"}) {
    r.answers.push_back({node, client.request(node, "fault_reset", 1.0, timeout_per_node, stop)});
    if (r.answers.back().answer.outcome != ParameterAnswer::Outcome::Accepted) break;
  }
  return r;
}

ParameterAnswer request_speed(ParameterClient& c, double speed_rad_s, double ramp_rad_s2, std::chrono::milliseconds timeout,
                              const std::function<bool()>& stop) {
  const auto ramp = c.request(kReferenceNode, kSpeedRampParameter, ramp_rad_s2, timeout, stop);
  if (ramp.outcome != ParameterAnswer::Outcome::Accepted) return ramp;
  return c.request(kReferenceNode, kSpeedReferenceParameter, speed_rad_s, timeout, stop);
}

}  // namespace drivebench::dds
