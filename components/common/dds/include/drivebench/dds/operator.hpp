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

/// The answer to a parameter request.
struct ParameterAnswer {
  enum class Outcome { Accepted, Refused, NoAnswer };
  Outcome outcome = Outcome::NoAnswer;
  double value = 0.0;   ///< value in force after the request
  std::string reason;   ///< refusal reason, or the listing for name "*"
};

/// Which run a drive is on, for operator tools, from the plants' Status
/// samples: the first run heard, then any run whose plant reports RUNNING, or
/// a new one once the current run's plant has ended (FINISHED, FAULT,
/// STOPPED). A second bench refused at start never reports RUNNING, so it
/// never takes over from the running one.
class RunTracker {
 public:
  /// Takes one status sample (any node); true when the current run changed.
  bool update(const msg::Status& st);
  std::uint64_t current() const { return run_; }

 private:
  std::uint64_t run_ = 0;
  bool ended_ = false;  ///< the current run's plant reported its end
};

/// Sends ParameterRequests on `<drive>/parameters` and waits for the matching
/// ParameterAck on `<drive>/parameter_acks`. A random request id tells our
/// answer from answers to other operators; the request is resent every 0.5 s
/// until answered (the node answers a repeated id without applying it again).
/// Each request names the drive's current run, read from the plant's Status
/// (or the one given with name_run), and the requests' writer is volatile: a
/// tool or a dashboard left open never replays a request into a later run.
class ParameterClient {
 public:
  ParameterClient(Participant& p, const std::string& drive);
  /// Requests name `run` from now on instead of the drive's current run.
  void name_run(std::uint64_t run) { named_run_ = run; }
  /// The drive's current run (RunTracker); 0 while no plant status arrived.
  std::uint64_t current_run();
  /// `stop` (optional) ends the wait early with NoAnswer.
  ParameterAnswer request(const std::string& node, const std::string& name, double value, std::chrono::milliseconds timeout,
                          const std::function<bool()>& stop = {});
  std::string request_topic() const { return w_.topic_name(); }
  /// How far discovery got, for a "no answer": "N participants discovered (P
  /// still there), requests matched R readers, answers matched W writers" (a
  /// bench has one of each per component with parameters: plant, controller,
  /// loadgen). No participant: the announcements (SPDP) did not get through;
  /// participants but no match: the endpoint exchange (EDP) did not; none
  /// still there: the bench ended meanwhile.
  std::string matching() const;

 private:
  const Participant& p_;
  Writer<msg::ParameterRequest> w_;
  Reader<msg::ParameterAck> r_;
  Reader<msg::Status> status_;
  std::uint64_t named_run_ = 0;
  RunTracker run_;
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
/// Operator speed references (`drivebench ref speed`, the dashboard) are
/// parameter requests to the scenario player, in lockstep and in real time
/// alike: the player (drivebench-loadgen) is the one writer of the loop topic
/// <drive>/reference, so a lockstep run keeps one reference per step (read by
/// seq, recorded without gaps) and the step at which the operator's set-point
/// took over is in the run file. The player ramps in simulated time.
inline constexpr const char* kReferenceNode = "loadgen";
inline constexpr const char* kSpeedReferenceParameter = "speed_reference";  ///< mech rad/s
inline constexpr const char* kSpeedRampParameter = "speed_ramp";            ///< mech rad/s^2, 0: a step

/// Sends the ramp rate, then the set-point; returns the set-point's answer
/// (or the ramp's refusal, or NoAnswer when no scenario player answered).
ParameterAnswer request_speed(ParameterClient& c, double speed_rad_s, double ramp_rad_s2, std::chrono::milliseconds timeout,
                              const std::function<bool()>& stop = {});

}  // namespace drivebench::dds
