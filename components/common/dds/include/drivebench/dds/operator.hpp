#pragma once
// Operator requests, shared by the CLI (`drivebench ref speed`, `param set`,
// `param list`, `fault reset`) and the dashboard (drivebench-webmon): the same
// topics, QoS and request/answer protocol wherever the operator sits.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivebench/dds/participant.hpp"
#include "drivebench/dds/topics.hpp"

namespace drivebench::dds {

/// Operator references go out with the real-time loop profile (best effort,
/// keep-last 1): they never block and never match the reliable lockstep
/// readers. Call on the options before creating the participant.
void use_operator_reference_qos(ParticipantOptions& o);

/// Writes operator speed references on `<drive>/reference`.
class ReferenceWriter {
 public:
  ReferenceWriter(Participant& p, const std::string& drive);
  /// One sample: seq `k` counts this writer's samples, `t` (s) is its wall time since start.
  void write(double speed_rad_s, double torque, double flux, std::uint64_t k, double t);
  int matched() const { return w_.matched(); }
  const std::string& topic_name() const { return w_.topic_name(); }

 private:
  Writer<msg::Reference> w_;
};

/// Speed (rpm) after `t` s of a ramp from `from` to `to` at `ramp` rpm/s (0: step).
double ramp_speed(double from, double to, double ramp, double t);

/// The answer to a parameter request.
struct ParameterAnswer {
  enum class Outcome { Accepted, Refused, NoAnswer };
  Outcome outcome = Outcome::NoAnswer;
  double value = 0.0;   ///< value in force after the request
  std::string reason;   ///< refusal reason, or the listing for name "*"
};

/// Sends ParameterRequests on `<drive>/parameters` and waits for the matching
/// ParameterAck on `<drive>/parameter_acks`. A random request id tells our
/// answer from answers to other operators; the request is resent every 0.5 s
/// until answered (the node answers a repeated id without applying it again).
class ParameterClient {
 public:
  ParameterClient(Participant& p, const std::string& drive);
  /// `stop` (optional) ends the wait early with NoAnswer.
  ParameterAnswer request(const std::string& node, const std::string& name, double value, std::chrono::milliseconds timeout,
                          const std::function<bool()>& stop = {});
  std::string request_topic() const { return w_.topic_name(); }

 private:
  Writer<msg::ParameterRequest> w_;
  Reader<msg::ParameterAck> r_;
};

/// One node's answer to one request of a fault reset.
struct NodeAnswer {
  std::string node;
  ParameterAnswer answer;
};

/// Fault reset, the operator's one intent "clear every latched fault of the
/// drive", for `drivebench fault reset` and the dashboard alike: parameter
/// fault_reset = 1 to the controller (its latch -- estimate or measurement
/// missing -- holds the inverter commanded off), then to the plant (its trip).
/// A refusal or no answer stops there: the reset did not happen as a whole.
struct FaultResetAnswer {
  std::vector<NodeAnswer> answers;  ///< in request order; the last is the one that failed, if any
  bool accepted() const;
  /// "controller: accepted; plant: accepted", or the refusal / no answer with its reason.
  std::string summary() const;
};
FaultResetAnswer reset_faults(ParameterClient& client, std::chrono::milliseconds timeout_per_node, const std::function<bool()>& stop = {});

}  // namespace drivebench::dds
