#include "drivebench/dds/reader_wakeup.hpp"

#include <thread>

namespace drivebench::dds {

void DataCallback::detach() {
  if (!reader_) return;
  armed_.store(false);
  while (in_flight_.load() > 0) std::this_thread::yield();
  reader_->set_listener(nullptr);
  reader_ = nullptr;
}

void LockstepTrigger::kick() {
  if (pending_.fetch_add(1, std::memory_order_acq_rel) != 0) return;  // the thread stepping now makes one more pass
  int answered = 1;
  for (;;) {
    while (!finished_.load(std::memory_order_acquire)) {
      Step s = Step::Finished;
      try {
        s = try_step_();
      } catch (...) {
        // Not on a Fast DDS thread: run() rethrows it on the watching thread,
        // where the component's error handling expects it.
        failure_ = std::current_exception();
      }
      if (s == Step::Waiting) break;
      if (s == Step::Finished) {
        {
          std::lock_guard lock(end_mutex_);
          finished_.store(true, std::memory_order_release);
        }
        end_cv_.notify_all();
        break;
      }
      steps_.fetch_add(1, std::memory_order_relaxed);
    }
    // Kicks that came during the pass (inputs that arrived after try_step
    // looked) get one more pass; none came: this thread is done stepping.
    if (pending_.compare_exchange_strong(answered, 0, std::memory_order_acq_rel)) return;
  }
}

LockstepTrigger::End LockstepTrigger::run(const std::function<bool(std::chrono::nanoseconds)>& watch, std::chrono::milliseconds every) {
  using Clock = std::chrono::steady_clock;
  kick();
  std::uint64_t seen = steps();
  auto last_step = Clock::now();
  End end = End::Finished;
  for (;;) {
    {
      std::unique_lock lock(end_mutex_);
      if (end_cv_.wait_for(lock, every, [this] { return finished_.load(std::memory_order_acquire); })) break;
    }
    const auto now = Clock::now();
    if (const auto n = steps(); n != seen) {
      seen = n;
      last_step = now;
    }
    if (watch(now - last_step)) {
      end = End::Stopped;
      break;
    }
    kick();  // a delivery whose callback raced with the end of a pass must not stall the loop
  }
  detach();
  if (failure_) std::rethrow_exception(failure_);
  return end;
}

void LockstepTrigger::detach() {
  finished_.store(true, std::memory_order_release);  // a pass in flight ends after its current step
  for (auto* c : callbacks_) c->detach();
  callbacks_.clear();
}

}  // namespace drivebench::dds
