#pragma once
// Ways to learn that a reader has data, besides Reader::wait()
// (DataReader::wait_for_unread_message): a WaitSet on the reader's
// data-available status condition, and a listener callback on Fast DDS's
// receive thread. `drivebench bench` measures them against each other
// (docs/performance.md). The lockstep loop runs its steps from the callbacks
// (LockstepTrigger): one thread wake-up per hop instead of two.
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "drivebench/dds/participant.hpp"

namespace drivebench::dds {

/// A WaitSet attached to one reader's data-available status condition.
class ReaderWaitSet {
 public:
  explicit ReaderWaitSet(fdds::DataReader* reader) : reader_(reader), waitset_(std::make_unique<fdds::WaitSet>()) {
    reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset_->attach_condition(reader_->get_statuscondition());
  }
  ~ReaderWaitSet() { waitset_->detach_condition(reader_->get_statuscondition()); }
  ReaderWaitSet(const ReaderWaitSet&) = delete;
  ReaderWaitSet& operator=(const ReaderWaitSet&) = delete;
  /// True when data is (or became) unread within `timeout`.
  bool wait(std::chrono::nanoseconds timeout) {
    if (reader_->get_unread_count() > 0) return true;
    fdds::ConditionSeq active;
    return waitset_->wait(active, to_duration(timeout)) == ReturnCode::RETCODE_OK;
  }

 private:
  fdds::DataReader* reader_;
  std::unique_ptr<fdds::WaitSet> waitset_;
};

/// Calls `on_data` from Fast DDS's receive thread whenever samples arrive on
/// `reader`; the callback takes them itself. detach() (or destruction) stops
/// the calls and waits for one still running; it must not be called from the
/// callback. Participant::on_data_available keeps one alive as long as the
/// reader, for callbacks that capture state shorter-lived than the participant.
class DataCallback : public fdds::DataReaderListener {
 public:
  DataCallback(fdds::DataReader* reader, std::function<void()> on_data) : reader_(reader), on_data_(std::move(on_data)) {
    reader_->set_listener(this, fdds::StatusMask::data_available());
  }
  ~DataCallback() override { detach(); }
  DataCallback(const DataCallback&) = delete;
  DataCallback& operator=(const DataCallback&) = delete;
  void on_data_available(fdds::DataReader*) override {
    // seq_cst with detach(): either detach sees this call in flight and waits
    // for it, or this call sees the callback disarmed.
    in_flight_.fetch_add(1);
    if (armed_.load()) on_data_();
    in_flight_.fetch_sub(1);
  }
  /// No call of `on_data` starts after this returns, and none still runs. Idempotent.
  void detach();

 private:
  fdds::DataReader* reader_;
  std::function<void()> on_data_;
  std::atomic<bool> armed_{true};
  std::atomic<int> in_flight_{0};
};

/// Runs a lockstep component's steps on whichever Fast DDS receive thread
/// delivered the last input they wait for, instead of waking a loop thread
/// (docs/performance.md, "The lockstep receive path"). `try_step` runs one
/// step when its inputs are at hand; it never blocks. One thread at a time
/// steps: a delivery that arrives while another thread steps leaves that
/// thread one more pass, so steps stay in order and no input is missed.
class LockstepTrigger {
 public:
  enum class Step { Stepped, Waiting, Finished };
  enum class End { Finished, Stopped };
  LockstepTrigger(Participant& participant, std::function<Step()> try_step)
      : participant_(participant), try_step_(std::move(try_step)) {}
  ~LockstepTrigger() { detach(); }
  LockstepTrigger(const LockstepTrigger&) = delete;
  LockstepTrigger& operator=(const LockstepTrigger&) = delete;
  /// Steps whenever a sample arrives on `reader`.
  template <class Msg>
  void wake_on(Reader<Msg>& reader) {
    callbacks_.push_back(&participant_.on_data_available(reader.raw(), [this] { kick(); }));
  }
  /// Steps until the inputs run out (or a step finished), from any thread.
  void kick();
  /// The calling thread kicks, then watches: it returns Finished once a step
  /// returned Finished, Stopped when `watch(idle)` (called every `every`,
  /// with the time since the last step) returns true. No step runs after it
  /// returns. An exception a step threw ends the run and is rethrown here.
  End run(const std::function<bool(std::chrono::nanoseconds idle)>& watch,
          std::chrono::milliseconds every = std::chrono::milliseconds(20));
  std::uint64_t steps() const { return steps_.load(std::memory_order_relaxed); }

 private:
  void detach();
  Participant& participant_;
  std::function<Step()> try_step_;
  std::vector<DataCallback*> callbacks_;  ///< owned by the participant
  std::atomic<int> pending_{0};           ///< kicks not yet answered by a pass; > 0 while a thread steps
  std::atomic<bool> finished_{false};
  std::atomic<std::uint64_t> steps_{0};
  std::exception_ptr failure_;  ///< thrown by a step; written before finished_, read after detach()
  std::mutex end_mutex_;  ///< the end only, never per step
  std::condition_variable end_cv_;
};

}  // namespace drivebench::dds
