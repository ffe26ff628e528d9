#pragma once
// The one place that knows Fast DDS: a participant created from the XML QoS
// profiles, and typed writers/readers on drive-scoped topics.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>
#include <stdexcept>
#include <string>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/step_filter.hpp"

namespace drivebench::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

inline eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds t) {
  return {static_cast<int32_t>(t.count() / 1000000000), static_cast<uint32_t>(t.count() % 1000000000)};
}

struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Profile names per class of topic, chosen in the scenario config.
using QosSelection = config::QosSelection;

/// Request: operator requests, the event profiles but always volatile (a
/// request never outlives its writer's run into a later one).
enum class TopicClass { Loop, State, Event, Monitor, Record, Request };

class Participant;
class DataCallback;

/// A participant's GUID prefix: which process (participant) an endpoint belongs to.
using ParticipantKey = std::array<std::uint8_t, 12>;

/// The readers a writer has matched, each by its participant (publication-
/// matched callbacks; Fast DDS 2.9 does not implement get_matched_subscriptions).
/// A count of matches cannot tell the drive's own readers from a monitor's.
class MatchedReaders final : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter* writer, const fdds::PublicationMatchedStatus& status) override;
  /// One entry per matched reader: its participant.
  std::vector<ParticipantKey> participants() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::array<std::uint8_t, 16>, ParticipantKey> readers_;  ///< reader GUID -> its participant
};

template <class Msg>
class Writer {
 public:
  Writer() = default;
  bool write(const Msg& m) { return writer_->write(const_cast<Msg*>(&m)); }
  int matched() const {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  /// Blocks until every matched reliable reader acknowledged what was written.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode::RETCODE_OK;
  }
  /// The participant of each matched reader.
  std::vector<ParticipantKey> matched_participants() const { return readers_ ? readers_->participants() : std::vector<ParticipantKey>{}; }
  const std::string& topic_name() const { return topic_; }
  fdds::DataWriter* raw() const { return writer_; }

 private:
  friend class Participant;
  fdds::DataWriter* writer_ = nullptr;
  const MatchedReaders* readers_ = nullptr;  ///< owned by the Participant (outlives the DataWriter)
  std::string topic_;
};

template <class Msg>
class Reader {
 public:
  Reader() = default;
  /// Takes the next unread sample; false if none.
  bool take(Msg& out) {
    if (stashed_) {
      out = stash_;
      stashed_ = false;
      return true;
    }
    return take_raw(out);
  }
  /// Takes the next unread sample and the participant that wrote it (not with take_seq's stash).
  bool take(Msg& out, ParticipantKey& from) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      from = writer_of(info);
      if (!admitted(from)) continue;
      return true;
    }
    return false;
  }
  /// From now on only the samples written by these participants are taken
  /// (take, take_latest, seq_at_hand, take_seq); the others are dropped and
  /// counted (refused()), e.g. commands of a writer that is not the run's controller.
  void admit_only(std::vector<ParticipantKey> writers) {
    admitted_ = std::move(writers);
    admit_all_ = false;
  }
  std::uint64_t refused() const { return refused_; }
  /// The writer of the last refused sample.
  const ParticipantKey& last_refused_writer() const { return last_refused_; }
  /// Takes everything unread and keeps the newest; false if nothing new.
  bool take_latest(Msg& out) {
    bool got = false;
    while (take(out)) got = true;
    return got;
  }
  /// Writers matched now (a writer unmatches when its participant leaves or its lease expires).
  int matched_writers() const {
    fdds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }
  /// Waits until a sample is available (or the timeout passes).
  bool wait(std::chrono::nanoseconds timeout) {
    if (stashed_) return true;
    return reader_->wait_for_unread_message(to_duration(timeout));
  }
  /// Lockstep, without waiting: true once the sample whose header.seq == seq,
  /// or a newer one (a gap), is at hand; older ones are discarded. It is kept
  /// for take_seq, which then answers at once.
  bool seq_at_hand(std::uint64_t seq) {
    for (;;) {
      if (stashed_) {
        if (stash_.header().seq() >= seq) return true;
        stashed_ = false;
      }
      if (!take_raw(stash_)) return false;
      stashed_ = true;
    }
  }
  /// Lockstep: returns the sample whose header.seq == seq, discarding older
  /// ones. A newer sample is kept for the next call. False on timeout (0: do
  /// not wait) or if the wanted seq was skipped (a gap), with `gap` set.
  bool take_seq(std::uint64_t seq, Msg& out, std::chrono::nanoseconds timeout, bool* gap = nullptr) {
    std::optional<std::chrono::steady_clock::time_point> deadline;  // read the clock only when waiting (the lockstep steps never do)
    for (;;) {
      if (seq_at_hand(seq)) {
        if (stash_.header().seq() != seq) {
          if (gap) *gap = true;
          return false;
        }
        out = stash_;
        stashed_ = false;
        return true;
      }
      if (timeout.count() <= 0) return false;
      const auto now = std::chrono::steady_clock::now();
      if (!deadline) deadline = now + timeout;
      if (now >= *deadline) return false;
      wait(std::min<std::chrono::nanoseconds>(*deadline - now, std::chrono::milliseconds(100)));
    }
  }
  int matched() const {
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }
  const std::string& topic_name() const { return topic_; }
  fdds::DataReader* raw() const { return reader_; }

 private:
  friend class Participant;
  bool take_raw(Msg& out) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode::RETCODE_OK) {
      // skip instance-state-only notifications
      if (info.valid_data && (admit_all_ || admitted(writer_of(info)))) return true;
    }
    return false;
  }
  static ParticipantKey writer_of(const fdds::SampleInfo& info) {
    ParticipantKey k{};
    for (std::size_t i = 0; i < k.size(); ++i) k[i] = info.publication_handle.value[i];
    return k;
  }
  bool admitted(const ParticipantKey& writer) {
    if (admit_all_) return true;
    for (const auto& a : admitted_)
      if (a == writer) return true;
    ++refused_;
    last_refused_ = writer;
    return false;
  }
  bool admit_all_ = true;
  std::vector<ParticipantKey> admitted_;
  std::uint64_t refused_ = 0;
  ParticipantKey last_refused_{};
  fdds::DataReader* reader_ = nullptr;
  std::string topic_;
  Msg stash_{};  ///< take_seq's look-ahead, valid while stashed_
  bool stashed_ = false;
};

struct ParticipantOptions {
  std::string name;            ///< e.g. "drive0/plant"
  int domain = 0;
  QosSelection qos;
  /// DDS Security: the scenario's `security:`; the environment
  /// (config::security_from_environment) is applied over it at creation.
  config::SecurityConfig security;
  std::string identity;        ///< security identity (certificate name): the component or tool role
  /// RTPS participant id, which fixes the participant's ports (Fast DDS moves
  /// on to the next free one). -1 (kComponentParticipantId): the lowest usable
  /// one, as the components take; -2 (kToolParticipantId): a tool's
  /// (dds/participant_ids.hpp). options() then holds the id taken (-1: Fast DDS chose).
  int participant_id = -1;
};

/// Adds the dds.sec.* properties of `identity` to `q` when `security` is enabled
/// (the builtin PKI-DH, Access-Permissions and AES-GCM-GMAC plugins); a missing
/// file is a config::ConfigError naming it.
void apply_security(fdds::DomainParticipantQos& q, const config::SecurityConfig& security, const std::string& identity);

class ParticipantEvents;  // participant.cpp: discovery and authentication log lines

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class Msg>
  Writer<Msg> writer(const std::string& topic, TopicClass cls);
  /// A reader of `topic`; with `every_nth` > 1 it gets only the samples whose
  /// header.seq is a multiple of it, filtered by the writers where they can
  /// (dds/step_filter.hpp).
  template <class Msg>
  Reader<Msg> reader(const std::string& topic, TopicClass cls, std::uint32_t every_nth = 1);

  /// Calls `on_data` on the receive thread that delivered samples to
  /// `reader` (dds/reader_wakeup.hpp). The callback object lives as long as
  /// the participant, so a Fast DDS thread never calls into a destroyed one;
  /// DataCallback::detach() stops the calls.
  DataCallback& on_data_available(fdds::DataReader* reader, std::function<void()> on_data);

  fdds::DomainParticipant* raw() const { return participant_; }
  /// DDS Security: remote participants this one has authenticated so far.
  int authenticated_participants() const;
  /// Remote participants discovered so far on this domain (any drive), and
  /// how many of them are still there (not removed or dropped since).
  int discovered_participants() const;
  int present_participants() const;
  const ParticipantOptions& options() const { return options_; }
  /// Profile name used for a class of topic on the writer / reader side.
  std::string writer_profile(TopicClass cls) const;
  std::string reader_profile(TopicClass cls) const;
  /// The every-Nth-step filters of this participant: evaluated on its writers
  /// for remote decimated readers, and on its own decimated readers.
  const StepFilterFactory& step_filter() const { return *step_filter_; }

 private:
  fdds::Topic* topic(const std::string& name, fdds::TypeSupport type);
  fdds::DataWriter* make_writer(fdds::Topic* t, TopicClass cls, MatchedReaders* listener);
  /// `t` is the topic or a content-filtered topic of it; `topic_name` the topic's name.
  fdds::DataReader* make_reader(fdds::TopicDescription* t, const std::string& topic_name, TopicClass cls);
  fdds::TopicDescription* every_nth_step(fdds::Topic* t, std::uint32_t every_nth);
  /// Appended to a refused writer/reader error when access control may be the cause.
  std::string permission_hint(const std::string& action) const;

  ParticipantOptions options_;
  std::unique_ptr<ParticipantEvents> events_;  ///< outlives participant_ (destructor)
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::ContentFilteredTopic*> filtered_topics_;
  std::unique_ptr<StepFilterFactory> step_filter_ = std::make_unique<StepFilterFactory>();  ///< outlives participant_ (destructor)
  std::vector<std::unique_ptr<MatchedReaders>> match_listeners_;  ///< destroyed after the entities (destructor)
  std::vector<std::unique_ptr<DataCallback>> data_callbacks_;     ///< detached before, destroyed after the entities
};

template <class Msg>
struct TopicType;  // specialised in topics.hpp: PubSub type for each message

template <class Msg>
Writer<Msg> Participant::writer(const std::string& name, TopicClass cls) {
  Writer<Msg> w;
  match_listeners_.push_back(std::make_unique<MatchedReaders>());
  w.readers_ = match_listeners_.back().get();
  w.writer_ = make_writer(topic(name, fdds::TypeSupport(new typename TopicType<Msg>::PubSub())), cls, match_listeners_.back().get());
  w.topic_ = name;
  return w;
}

template <class Msg>
Reader<Msg> Participant::reader(const std::string& name, TopicClass cls, std::uint32_t every_nth) {
  Reader<Msg> r;
  fdds::Topic* t = topic(name, fdds::TypeSupport(new typename TopicType<Msg>::PubSub()));
  r.reader_ = make_reader(every_nth > 1 ? every_nth_step(t, every_nth) : t, name, cls);
  r.topic_ = name;
  return r;
}

/// CLOCK_MONOTONIC in ns: the publish stamp of every sample.
std::int64_t monotonic_ns();

}  // namespace drivebench::dds
