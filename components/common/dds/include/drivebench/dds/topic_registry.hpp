#pragma once
// The loop topics seen from tools that do not know the message types at
// compile time (`drivebench topic`, `drivebench replay`): each topic's type
// name and recorded fields, type-erased readers that hand out recorded cells
// (the layout of recording.hpp) and writers that take them back, and a
// passive observer of the builtin discovery of a domain.
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivebench/dds/participant.hpp"
#include "drivebench/dds/recording.hpp"

namespace drivebench::dds {

struct LoopTopicInfo {
  LoopTopic id;
  std::string suffix;     ///< "measurements"
  std::string type_name;  ///< "drivebench::msg::Measurements" (as registered with DDS)
  std::vector<record::FieldSpec> fields;  ///< record_fields<Msg>()
  /// Index of `field` in `fields`, or nullopt.
  std::optional<std::size_t> field_index(const std::string& field) const;
};

/// The six loop topics, in LoopTopic order.
const std::vector<LoopTopicInfo>& loop_topics();

/// A loop topic named by suffix ("estimate") or full name ("drive0/estimate").
struct TopicRef {
  const LoopTopicInfo* info = nullptr;
  std::string drive;       ///< from the full name, else `default_drive`
  std::string full_name;   ///< "<drive>/<suffix>"
};
/// Resolves `name`; nullopt if it is no loop topic (the caller names it in its error).
std::optional<TopicRef> resolve_loop_topic(const std::string& name, const std::string& default_drive);

/// Inverse of record_cells: fills `m` from one recorded row (`cells` in record_fields<Msg>() order).
template <class Msg>
void from_cells(const std::vector<record::Cell>& cells, Msg& m);

/// A reader of a loop topic that yields recorded rows.
class CellReader {
 public:
  virtual ~CellReader() = default;
  virtual bool take(std::vector<record::Cell>& row) = 0;
  virtual bool wait(std::chrono::nanoseconds timeout) = 0;
  virtual int matched() const = 0;
};
std::unique_ptr<CellReader> make_cell_reader(Participant& p, LoopTopic t, const std::string& topic, TopicClass cls);

/// A writer of a loop topic fed with recorded rows.
class CellWriter {
 public:
  virtual ~CellWriter() = default;
  virtual bool write(const std::vector<record::Cell>& row) = 0;
  virtual int matched() const = 0;
  virtual std::vector<ParticipantKey> matched_participants() const = 0;
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};
std::unique_ptr<CellWriter> make_cell_writer(Participant& p, LoopTopic t, const std::string& topic, TopicClass cls);

/// Topics for monitors that are no loop topics (not recorded, no LoopTopic id)
/// but that `topic echo` prints field by field like one: `telemetry`.
struct MonitorTopicInfo {
  std::string suffix;     ///< "telemetry"
  std::string type_name;  ///< "drivebench::msg::Telemetry"
  std::vector<record::FieldSpec> fields;
  std::optional<std::size_t> field_index(const std::string& field) const;
};
const std::vector<MonitorTopicInfo>& monitor_topics();
struct MonitorTopicRef {
  const MonitorTopicInfo* info = nullptr;
  std::string drive;
  std::string full_name;
};
/// Resolves a monitor topic by suffix or full name; nullopt if `name` is none.
std::optional<MonitorTopicRef> resolve_monitor_topic(const std::string& name, const std::string& default_drive);
/// A reader of a monitor topic yielding rows in `fields` order (reliable,
/// transient-local events profile, so the retained windows arrive first).
std::unique_ptr<CellReader> make_monitor_cell_reader(Participant& p, const MonitorTopicRef& ref);
/// Flattens a Telemetry sample (fields of monitor_topics() "telemetry": each
/// Stat as <name>_min, <name>_max, <name>_mean).
void telemetry_cells(const msg::Telemetry& t, std::vector<record::Cell>& out);

/// One endpoint of a topic seen through builtin discovery (local ones excluded).
struct DiscoveredEndpoint {
  std::string topic;
  std::string type_name;
  bool writer = false;
  bool reliable = false;
  std::string durability;  ///< "volatile", "transient_local", "transient", "persistent"
  std::string guid;
};

struct DiscoveredTopic {
  std::string name;
  std::string type_name;
  int writers = 0;
  int readers = 0;
  std::set<std::string> writer_reliability;  ///< "reliable" / "best_effort" of its writers
  std::set<std::string> writer_durability;
  std::set<std::string> reader_reliability;
};

/// A participant of its own on `domain` that only listens to discovery
/// (it creates no topics, so it never shows up in its own list).
class TopicDiscovery {
 public:
  explicit TopicDiscovery(int domain);
  ~TopicDiscovery();
  TopicDiscovery(const TopicDiscovery&) = delete;
  TopicDiscovery& operator=(const TopicDiscovery&) = delete;
  /// Topics of the endpoints alive now, sorted by name.
  std::vector<DiscoveredTopic> topics() const;
  /// Participants alive now (their names).
  std::vector<std::string> participants() const;

  struct State;  // shared with the listener

 private:
  std::unique_ptr<State> state_;
  std::unique_ptr<fdds::DomainParticipantListener> listener_;
  fdds::DomainParticipant* participant_ = nullptr;
};

/// The QoS profile file for tools started outside a scenario: `explicit_file`
/// if given, else $DRIVEBENCH_QOS, else config/qos/drivebench.xml found from the
/// current directory or from the executable's directory upwards. Empty if none.
std::string find_qos_file(const std::string& explicit_file = "");

/// $DRIVEBENCH_DOMAIN if set, else 0 (the scenarios' default domain).
int default_domain();

/// A participant for a tool (`name` e.g. "drive0/topic-echo"): default
/// profile names of config::QosSelection from `qos_file`; `identity` is the
/// tool's DDS Security role ("operator", "monitor", "webmon"), used when
/// $DRIVEBENCH_SECURITY_DIR turns security on; it takes a tool's participant id (dds/participant_ids.hpp).
ParticipantOptions tool_participant(const std::string& name, int domain, const std::string& qos_file, const std::string& identity);

}  // namespace drivebench::dds
