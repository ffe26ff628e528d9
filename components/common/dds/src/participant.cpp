#include "drivebench/dds/participant.hpp"

#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/dds/reader_wakeup.hpp"
#include "drivebench/dds/secure_match_lock.hpp"
#include "drivebench/dds/thread_id_cache.hpp"
#include "drivebench/dds/topics.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <sstream>
#include <mutex>
#include <optional>
#include <set>
#include <time.h>

namespace drivebench::dds {

namespace {

using eprosima::fastrtps::Duration_t;

Duration_t seconds_to_duration(double s) {
  const auto ns = static_cast<std::int64_t>(s * 1e9);
  return {static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000)};
}

void load_profiles_once(const std::string& file) {
  static std::mutex m;
  static std::set<std::string> loaded;
  std::lock_guard lock(m);
  if (file.empty() || loaded.count(file)) return;
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode::RETCODE_OK)
    throw DdsError(file + ": cannot load the Fast DDS XML QoS profiles (missing file or invalid XML)");
  loaded.insert(file);
}

/// Topics only a plant writes (emulator, replay, a hardware bridge): several
/// plants may publish them at once and the strongest live one is read.
bool plant_owned(const std::string& topic) {
  for (const char* suffix : {"/measurements", "/plant_truth"}) {
    const std::string sfx(suffix);
    if (topic.size() > sfx.size() && topic.compare(topic.size() - sfx.size(), sfx.size(), sfx) == 0) return true;
  }
  return false;
}
/// Fast DDS accepts only file:// URIs with an absolute path.
std::string file_uri(const std::string& path) { return "file://" + path; }

}  // namespace

/// Logs which remote participants this one discovers, authenticates, refuses
/// and loses. With DDS Security on these go to the component's log (info): a
/// secured bench that does not match is diagnosed from them (docs/security.md).
/// Without security, discovery is logged at debug level only.
class ParticipantEvents : public fdds::DomainParticipantListener {
 public:
  ParticipantEvents(std::string name, bool secured) : name_(std::move(name)), level_(secured ? spdlog::level::info : spdlog::level::debug) {}

  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const char* what = info.status == S::DISCOVERED_PARTICIPANT ? "discovered"
                       : info.status == S::REMOVED_PARTICIPANT  ? "removed"
                       : info.status == S::DROPPED_PARTICIPANT  ? "dropped (lease expired)"
                                                                : nullptr;
    if (!what) return;  // CHANGED_QOS_PARTICIPANT: every re-announcement
    const bool found = info.status == S::DISCOVERED_PARTICIPANT;
    present_.fetch_add(found ? 1 : -1, std::memory_order_relaxed);
    if (found) discovered_.fetch_add(1, std::memory_order_relaxed);
    spdlog::log(level_, "DDS participant '{}' {}: {} {}", name_, what, guid_text(info.info.m_guid), info.info.m_participantName.to_string());
  }

#if HAVE_SECURITY
  void onParticipantAuthentication(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHENTICATION_STATUS;
    const std::string guid = guid_text(info.guid);
    if (info.status == S::AUTHORIZED_PARTICIPANT) {
      spdlog::log(level_, "DDS Security: '{}' authenticated {}", name_, guid);
      authenticated_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // A refused participant is refused again at each of its announcements.
    std::lock_guard lock(mutex_);
    if (refused_.insert(guid).second)
      spdlog::warn("DDS Security: '{}' refused {} (authentication or permissions failed; not logged again)", name_, guid);
  }
#endif
  int authenticated() const { return authenticated_.load(std::memory_order_relaxed); }
  int discovered() const { return discovered_.load(std::memory_order_relaxed); }
  int present() const { return present_.load(std::memory_order_relaxed); }

 private:
  static std::string guid_text(const eprosima::fastrtps::rtps::GUID_t& g) {
    std::ostringstream os;
    os << g.guidPrefix;
    return os.str();
  }
  std::string name_;
  spdlog::level::level_enum level_;
  std::atomic<int> authenticated_{0};
  std::atomic<int> discovered_{0};  ///< remote participants discovered so far
  std::atomic<int> present_{0};     ///< of those, not removed or dropped since
  std::mutex mutex_;
  std::set<std::string> refused_;
};

namespace {

/// Fast DDS 2.9 creates its shared-memory segments (the transport's
/// /dev/shm/fastrtps_*, data-sharing's fast_datasharing_*) with mode 0644 and
/// forces it with fchmod whatever the umask: every local user could read the
/// loop samples there, outside DDS Security. A secured participant therefore
/// keeps only its other transports, UDPv4 (loopback on one host) where that
/// leaves none; its writers and readers turn data-sharing off (make_writer,
/// make_reader). True if it dropped a shared-memory transport.
bool drop_shared_memory(fdds::DomainParticipantQos& q) {
  namespace rtps = eprosima::fastdds::rtps;
  auto& t = q.transport();
  std::vector<std::shared_ptr<rtps::TransportDescriptorInterface>> kept;
  bool udpv4 = false;
  bool dropped = t.use_builtin_transports;
  for (const auto& d : t.user_transports) {
    if (std::dynamic_pointer_cast<rtps::SharedMemTransportDescriptor>(d)) {
      dropped = true;
      continue;
    }
    udpv4 = udpv4 || std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(d) != nullptr;
    kept.push_back(d);
  }
  // The built-in transports are shared memory and UDPv4: keep the UDPv4 one, as Fast DDS would build it.
  if ((t.use_builtin_transports || kept.empty()) && !udpv4) {
    auto d = std::make_shared<rtps::UDPv4TransportDescriptor>();
    d->sendBufferSize = t.send_socket_buffer_size;
    d->receiveBufferSize = t.listen_socket_buffer_size;
    kept.push_back(d);
  }
  t.use_builtin_transports = false;
  t.user_transports = std::move(kept);
  return dropped;
}

}  // namespace

void apply_security(fdds::DomainParticipantQos& q, const config::SecurityConfig& security, const std::string& identity) {
  if (!security.enabled) return;
  if (drop_shared_memory(q))
    spdlog::info("DDS Security on: shared-memory transport and data-sharing off, UDP instead "
                 "(Fast DDS creates its /dev/shm segments readable by every local user)");
  const std::string who = security.identity.empty() ? identity : security.identity;
  const auto f = config::security_files(security, who);
  auto& props = q.properties().properties();
  auto set = [&props](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", file_uri(f.ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", file_uri(f.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", file_uri(f.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", file_uri(f.ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", file_uri(f.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", file_uri(f.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

Participant::Participant(const ParticipantOptions& options) : options_(options) {
  // Discovery announces the TypeObjects that are in the factory (content
  // filters and dynamic tools need them). The generated constructors no longer
  // register them (idl/strip_constructor_registration.cmake): done here, once,
  // before this process's first participant starts discovery.
  register_type_objects();
  load_profiles_once(options_.qos.file);
  // SPDLOG_LEVEL=debug shows, among others, each remote participant this one
  // discovers and loses (docs/fastdds-findings.md): in every process with a participant.
  static std::once_flag log_levels;
  std::call_once(log_levels, [] { spdlog::cfg::load_env_levels(); });
  // Referencing the cache links src/thread_id_cache.cpp into every process
  // with a participant; without it each Fast DDS call costs gettid syscalls.
  if (!thread_id_cache_active())
    spdlog::info("gettid cache off (DRIVEBENCH_GETTID_SYSCALL=1, or syscall() is not drivebench's): "
                 "Fast DDS's debug asserts call the kernel in every step");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pqos;
  if (!options_.qos.file.empty()) {
    if (factory->get_participant_qos_from_profile(options_.qos.participant, pqos) != ReturnCode::RETCODE_OK)
      throw DdsError(options_.qos.file + ": no participant profile named '" + options_.qos.participant + "'");
  }
  pqos.name(options_.name);
  // A component's id: see participant_ids.hpp. The lock is held until the
  // participant exists, so that its port files are there for the next one.
  std::optional<ParticipantIdLock> id_lock;
  if (options_.participant_id == kComponentParticipantId || options_.participant_id == kToolParticipantId) {
    const bool tool = options_.participant_id == kToolParticipantId;
    id_lock.emplace();
    options_.participant_id = free_participant_id(pqos.wire_protocol().port, options_.domain, tool ? kToolParticipantIds : kComponentParticipantIds,
                                                  tool ? next_tool_participant_id() : 0);
  }
  if (options_.participant_id >= 0) pqos.wire_protocol().participant_id = options_.participant_id;
  options_.security = config::security_from_environment(options_.security);
  apply_security(pqos, options_.security, options_.identity);
  if (options_.security.enabled && !secure_match_lock_active())
    spdlog::warn("Fast DDS security matching not serialised (DRIVEBENCH_SECURE_MATCH_UNLOCKED=1, or the symbols are not drivebench's): "
                 "a participant discovered beside another may never authenticate (docs/security.md)");
  events_ = std::make_unique<ParticipantEvents>(options_.name, options_.security.enabled);
  // StatusMask::none(): discovery callbacks ignore the mask, and no reader or
  // writer status reaches this listener instead of the entity's own.
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options_.domain), pqos, events_.get(), fdds::StatusMask::none());
  if (!participant_) {
    // Fast DDS says no more than "initialization error" when a certificate or
    // a permissions document is refused.
    const std::string who = options_.security.identity.empty() ? options_.identity : options_.security.identity;
    throw DdsError("cannot create DDS participant '" + options_.name + "' on domain " + std::to_string(options_.domain) +
                   (options_.security.enabled ? " (DDS Security identity '" + who + "' in " + options_.security.dir +
                                                    " refused: certificate not signed by the CA, permissions not for this subject or badly signed, or expired)"
                                              : ""));
  }
  id_lock.reset();
  if (participant_->register_content_filter_factory(kStepFilterClass, step_filter_.get()) != ReturnCode::RETCODE_OK)
    throw DdsError("cannot register the " + std::string(kStepFilterClass) + " content filter on '" + options_.name + "'");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw DdsError("cannot create publisher/subscriber for '" + options_.name + "'");
}

Participant::~Participant() {
  for (auto& c : data_callbacks_) c->detach();
  // Which side filtered a decimated recorder's samples: on a writer's
  // participant the skipped steps were never sent.
  if (step_filter_->evaluated() > 0)
    spdlog::info("{}: every-Nth-step filters let {} of {} samples through", options_.name, step_filter_->passed(), step_filter_->evaluated());
  if (participant_) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

int Participant::authenticated_participants() const { return events_->authenticated(); }

int Participant::discovered_participants() const { return events_->discovered(); }

int Participant::present_participants() const { return events_->present(); }

DataCallback& Participant::on_data_available(fdds::DataReader* reader, std::function<void()> on_data) {
  data_callbacks_.push_back(std::make_unique<DataCallback>(reader, std::move(on_data)));
  return *data_callbacks_.back();
}

fdds::Topic* Participant::topic(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  type.register_type(participant_);
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create topic '" + name + "' of type " + type.get_type_name());
  topics_[name] = t;
  return t;
}

std::string Participant::writer_profile(TopicClass cls) const {
  switch (cls) {
    case TopicClass::Loop: return options_.qos.loop_writer;
    case TopicClass::State: return options_.qos.state_writer;
    case TopicClass::Event: return options_.qos.event_writer;
    case TopicClass::Request: return options_.qos.event_writer;
    case TopicClass::Monitor: return options_.qos.loop_writer;
    case TopicClass::Record: return options_.qos.loop_writer;
  }
  return {};
}

std::string Participant::reader_profile(TopicClass cls) const {
  switch (cls) {
    case TopicClass::Loop: return options_.qos.loop_reader;
    case TopicClass::State: return options_.qos.state_reader;
    case TopicClass::Event: return options_.qos.event_reader;
    case TopicClass::Request: return options_.qos.event_reader;
    case TopicClass::Monitor: return options_.qos.monitor_reader;
    case TopicClass::Record: return options_.qos.record_reader;
  }
  return {};
}

std::string Participant::permission_hint(const std::string& action) const {
  if (!options_.security.enabled) return {};
  const std::string who = options_.security.identity.empty() ? options_.identity : options_.security.identity;
  return " (DDS Security is on: refused also when identity '" + who + "' has no permission to " + action + " this topic)";
}

void MatchedReaders::on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& status) {
  std::array<std::uint8_t, 16> guid{};
  for (std::size_t i = 0; i < guid.size(); ++i) guid[i] = status.last_subscription_handle.value[i];
  ParticipantKey participant{};
  std::copy_n(guid.begin(), participant.size(), participant.begin());
  std::lock_guard<std::mutex> lock(mutex_);
  if (status.current_count_change > 0)
    readers_[guid] = participant;
  else if (status.current_count_change < 0)
    readers_.erase(guid);
}

std::vector<ParticipantKey> MatchedReaders::participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ParticipantKey> out;
  out.reserve(readers_.size());
  for (const auto& [guid, participant] : readers_) out.push_back(participant);
  return out;
}

fdds::DataWriter* Participant::make_writer(fdds::Topic* t, TopicClass cls, MatchedReaders* listener) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  const std::string profile = writer_profile(cls);
  if (!options_.qos.file.empty() &&
      publisher_->get_datawriter_qos_from_profile(profile, q) != ReturnCode::RETCODE_OK)
    throw DdsError(options_.qos.file + ": no data_writer profile named '" + profile + "'");
  if (cls == TopicClass::Loop && options_.qos.deadline > 0.0) q.deadline().period = seconds_to_duration(options_.qos.deadline);
  if (plant_owned(t->get_name()) && !options_.qos.file.empty()) {
    // Plant swap: EXCLUSIVE ownership with the configured strength and
    // MANUAL_BY_TOPIC liveliness (each write asserts it) from the overlay
    // profile; Fast DDS 2.9.1 hands ownership over from a killed writer only
    // with MANUAL_BY_TOPIC (FASTDDS-NOTES). Everything else stays the class profile's.
    fdds::DataWriterQos overlay;
    if (publisher_->get_datawriter_qos_from_profile(options_.qos.plant_writer, overlay) != ReturnCode::RETCODE_OK)
      throw DdsError(options_.qos.file + ": no data_writer profile named '" + options_.qos.plant_writer +
                     "' (ownership and liveliness of the plant topics)");
    q.ownership() = overlay.ownership();
    q.ownership_strength() = overlay.ownership_strength();
    q.liveliness() = overlay.liveliness();
    if (options_.qos.ownership_strength >= 0) q.ownership_strength().value = static_cast<uint32_t>(options_.qos.ownership_strength);
  }
  if (options_.security.enabled) q.data_sharing().off();  // its segments are readable by every local user (drop_shared_memory)
  // Operator requests are volatile whatever the event profile says: a tool's
  // (or a dashboard's) transient-local history replayed its old requests into
  // every later run on the domain.
  if (cls == TopicClass::Request) q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataWriter* w = publisher_->create_datawriter(t, q, listener, fdds::StatusMask::publication_matched());
  if (!w) throw DdsError("cannot create writer on '" + t->get_name() + "' with profile '" + profile + "'" + permission_hint("publish"));
  return w;
}

fdds::TopicDescription* Participant::every_nth_step(fdds::Topic* t, std::uint32_t every_nth) {
  const std::string name = t->get_name() + "/every_" + std::to_string(every_nth);
  if (auto it = filtered_topics_.find(name); it != filtered_topics_.end()) return it->second;
  auto* cft = participant_->create_contentfilteredtopic(name, t, step_filter_expression(every_nth), {}, kStepFilterClass);
  if (!cft) throw DdsError("cannot create the every-" + std::to_string(every_nth) + "-steps filter on '" + t->get_name() + "'");
  filtered_topics_[name] = cft;
  return cft;
}

fdds::DataReader* Participant::make_reader(fdds::TopicDescription* t, const std::string& topic_name, TopicClass cls) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  const std::string profile = reader_profile(cls);
  if (!options_.qos.file.empty() &&
      subscriber_->get_datareader_qos_from_profile(profile, q) != ReturnCode::RETCODE_OK)
    throw DdsError(options_.qos.file + ": no data_reader profile named '" + profile + "'");
  // A reader requests a deadline no shorter than the writer offers (else incompatible).
  if (cls == TopicClass::Loop && options_.qos.deadline > 0.0) q.deadline().period = seconds_to_duration(options_.qos.deadline);
  if (plant_owned(topic_name) && !options_.qos.file.empty()) {
    // Every reader of a plant topic (loop, record or monitor) must be EXCLUSIVE
    // too: an ownership kind that differs from the writer's does not match.
    fdds::DataReaderQos overlay;
    if (subscriber_->get_datareader_qos_from_profile(options_.qos.plant_reader, overlay) != ReturnCode::RETCODE_OK)
      throw DdsError(options_.qos.file + ": no data_reader profile named '" + options_.qos.plant_reader +
                     "' (ownership and liveliness of the plant topics)");
    q.ownership() = overlay.ownership();
    q.liveliness() = overlay.liveliness();
  }
  // A recorder takes every loop topic: over data-sharing each sample woke one
  // listener thread per reader (six per step). Over the shared-memory
  // transport one receive thread drains them together. Measured in lockstep,
  // 2-core VM: the logger's CPU fell from 3.7-4.2 s to 2.3-2.8 s per 20 000
  // steps (docs/performance.md). The shipped profiles are all off data-sharing
  // now (fastdds-findings.md); this keeps a lab's own profile file from
  // turning it back on for the recorder.
  if (cls == TopicClass::Record || options_.security.enabled) q.data_sharing().off();  // secured: see drop_shared_memory
  // A volatile writer does not match a reader that requests more (make_writer).
  if (cls == TopicClass::Request) q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataReader* r = subscriber_->create_datareader(t, q);
  if (!r) throw DdsError("cannot create reader on '" + topic_name + "' with profile '" + profile + "'" + permission_hint("subscribe"));
  return r;
}

}  // namespace drivebench::dds
