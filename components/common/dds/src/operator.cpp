#include "drivebench/dds/operator.hpp"

#include <algorithm>
#include <random>
#include <thread>

#include "drivebench/dds/node_runtime.hpp"

namespace drivebench::dds {

using namespace std::chrono_literals;

ParameterClient::ParameterClient(Participant& p, const std::string& drive)
    : p_(p),
      w_(p.writer<msg::ParameterRequest>(topic_name<msg::ParameterRequest>(drive), TopicClass::Event)),
      r_(p.reader<msg::ParameterAck>(topic_name<msg::ParameterAck>(drive), TopicClass::Event)) {}

ParameterAnswer ParameterClient::request(const std::string& node, const std::string& name, double value, std::chrono::milliseconds timeout,
                                         const std::function<bool()>& stop) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  wait_matched({{[this] { return w_.matched(); }, 1}, {[this] { return r_.matched(); }, 1}}, timeout);
  const std::uint64_t id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
  msg::ParameterRequest req;
  req.request_id(id);
  req.node(node);
  req.name(name);
  req.value(value);
  msg::ParameterAck ack;
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline && !(stop && stop())) {
    if (std::chrono::steady_clock::now() >= next_send) {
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
         " still there), requests matched " + std::to_string(w_.matched()) + " readers, answers matched " + std::to_string(r_.matched_writers()) + " writers";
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
