#pragma once
// Two more ways to learn that a reader has data, besides Reader::wait()
// (DataReader::wait_for_unread_message): a WaitSet on the reader's
// data-available status condition, and a listener callback on Fast DDS's
// receive thread. `drivebench bench` measures the three against each other
// (docs/performance.md); the loop components use Reader::wait().
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <functional>
#include <memory>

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
/// `reader`; the callback takes them itself. Removed again on destruction.
class DataCallback : public fdds::DataReaderListener {
 public:
  DataCallback(fdds::DataReader* reader, std::function<void()> on_data) : reader_(reader), on_data_(std::move(on_data)) {
    reader_->set_listener(this, fdds::StatusMask::data_available());
  }
  ~DataCallback() override { reader_->set_listener(nullptr); }
  DataCallback(const DataCallback&) = delete;
  DataCallback& operator=(const DataCallback&) = delete;
  void on_data_available(fdds::DataReader*) override { on_data_(); }

 private:
  fdds::DataReader* reader_;
  std::function<void()> on_data_;
};

}  // namespace drivebench::dds
