#pragma once
// The one place that loads and validates drivebench YAML: motors, scenarios
// (plant, estimator, controller, load, reference, QoS, criteria).
#include <string>

#include "drivebench/config/node.hpp"
#include "drivebench/core/drive_controller.hpp"
#include "drivebench/core/motor_identification.hpp"
#include "drivebench/core/motor_parameters.hpp"
#include "drivebench/core/plant.hpp"
#include "drivebench/core/scenario_player.hpp"
#include "drivebench/core/speed_estimator.hpp"

namespace drivebench::config {

/// Names of the Fast DDS XML profiles a process uses for each class of topic.
struct QosSelection {
  std::string file;                       ///< XML profiles file (absolute after loading)
  std::string participant = "drivebench.participant";
  std::string loop_writer = "lockstep.writer";
  std::string loop_reader = "lockstep.reader";
  std::string record_reader = "lockstep.reader";  ///< the logger's loop-topic readers
  std::string state_writer = "state.writer";
  std::string state_reader = "state.reader";
  std::string event_writer = "events.writer";
  std::string event_reader = "events.reader";
  std::string monitor_reader = "monitor.reader";
  double deadline = 0.0;                  ///< s; > 0 sets DEADLINE on loop writers/readers (real time)
};

enum class TimingMode { Lockstep, Realtime };
enum class Feedback { Encoder, Estimator };

struct RealtimeConfig {
  int late_limit = 100;        ///< consecutive periods without a fresh command before the plant disables the inverter
  double start_delay = 0.0;    ///< s of wall time to wait after all components are ready
};

struct Criteria {
  double speed_tracking_percent = 2.0;   ///< steady-state |ref - true| / |ref| bound, %
  double settle_time = 1.0;              ///< s after each reference change before the band applies
  double estimator_error_percent = -1.0; ///< < 0: not judged
  double max_current = -1.0;             ///< A peak; < 0: not judged
};

struct ScenarioConfig {
  std::string file;          ///< absolute path of the scenario file
  std::string text;          ///< the file's text (recorded as an attribute)
  std::string motor_file;    ///< plant motor file (absolute)
  std::string name;
  std::string description;
  std::string drive = "drive0";
  int domain = 0;
  TimingMode mode = TimingMode::Lockstep;
  double duration = 1.0;            ///< s
  double control_period = 1e-4;     ///< s
  core::PlantConfig plant;
  core::MotorParameters controller_motor;  ///< the controller's/estimator's view (mismatch runs)
  core::EstimatorConfig estimator;
  core::ControllerConfig controller;
  Feedback feedback = Feedback::Encoder;
  core::ScenarioPlayerConfig player;
  RealtimeConfig realtime;
  QosSelection qos;
  Criteria criteria;
  std::string pending;       ///< non-empty: the scenario needs something not built yet (reason)

  std::uint64_t steps() const;  ///< number of control steps in `duration`
};

core::MotorParameters load_motor(const std::string& path);
ScenarioConfig load_scenario(const std::string& path);
/// Applies a mode override (e.g. `drivebench run --mode realtime`): switches QoS defaults too.
void set_mode(ScenarioConfig& s, TimingMode mode);

// Section parsers, one file each (src/<section>_section.cpp).
core::MotorParameters parse_motor(const Node& n);
core::PlantConfig parse_plant(const Node& n, const core::MotorParameters& motor);
core::EstimatorConfig parse_estimator(const Node& n);
core::ControllerConfig parse_controller(const Node& n, Feedback& feedback);
core::ProfileSpec parse_profile(const Node& n, double unit_scale);

/// Hand-measured identification tests (thesis section 2.3), e.g.
/// config/identification/thesis-measurements.yaml.
core::IdentificationMeasurements load_identification_measurements(const std::string& path);
core::IdentificationMeasurements parse_identification(const Node& n);

/// Directory of a file path ("" -> ".").
std::string directory_of(const std::string& path);
/// Resolves `p` relative to directory `base` unless absolute.
std::string resolve_path(const std::string& base, const std::string& p);

}  // namespace drivebench::config
