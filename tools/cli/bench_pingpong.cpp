#include "bench_pingpong.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "child_process.hpp"
#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/reader_wakeup.hpp"

namespace drivebench::cli {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {
/// The seq that tells the pong to stop (written a few times: best effort may lose one).
constexpr std::uint64_t kStop = std::numeric_limits<std::uint64_t>::max();

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

/// Reader::wait(), or the WaitSet when there is one.
template <class Msg>
bool wait_for(dds::Reader<Msg>& r, dds::ReaderWaitSet* ws, std::chrono::nanoseconds timeout) {
  return ws ? ws->wait(timeout) : r.wait(timeout);
}
}  // namespace

const char* receive_name(Receive r) {
  switch (r) {
    case Receive::Wait: return "wait";
    case Receive::WaitSet: return "waitset";
    case Receive::Listener: return "listener";
  }
  return "?";
}

Receive parse_receive(const std::string& name) {
  for (Receive r : {Receive::Wait, Receive::WaitSet, Receive::Listener})
    if (name == receive_name(r)) return r;
  throw std::invalid_argument("unknown receive mode '" + name + "' (wait, waitset, listener)");
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

int pong_main(const config::ScenarioConfig& s, Receive receive) {
  auto popts = dds::participant_options(s, "pong");
  popts.identity = "controller";  // the pong writes inverter commands
  dds::Participant p(popts);
  auto in = p.reader<msg::Measurements>(dds::topic_name<msg::Measurements>(s.drive), dds::TopicClass::Loop);
  auto out = p.writer<msg::InverterCommand>(dds::topic_name<msg::InverterCommand>(s.drive), dds::TopicClass::Loop);
  std::atomic<bool> stop{false};
  // Answers everything readable; duplicates (resends) are answered again.
  auto answer = [&, m = msg::Measurements{}, c = msg::InverterCommand{}]() mutable {
    while (in.take(m)) {
      if (m.header().seq() == kStop) {
        stop = true;
        continue;
      }
      c.header(m.header());
      out.write(c);
    }
  };
  const auto deadline = Clock::now() + 300s;
  if (receive == Receive::Listener) {
    dds::DataCallback callback(in.raw(), answer);
    while (!stop && Clock::now() < deadline) std::this_thread::sleep_for(5ms);
  } else {
    std::unique_ptr<dds::ReaderWaitSet> ws;
    if (receive == Receive::WaitSet) ws = std::make_unique<dds::ReaderWaitSet>(in.raw());
    while (!stop && Clock::now() < deadline)
      if (wait_for(in, ws.get(), 100ms)) answer();
  }
  return stop ? 0 : 1;
}

PingPongResult ping_pong(const PingPongSpec& spec) {
  const auto& s = spec.scenario;
  const pid_t child = spawn(spec.pong_argv, "/dev/null", {});
  auto reap_child = [child](bool force) {
    if (force) kill(child, SIGKILL);
    int st = 0;
    for (int i = 0; i < 500; ++i) {  // 5 s
      if (waitpid(child, &st, WNOHANG) == child) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      std::this_thread::sleep_for(10ms);
    }
    kill(child, SIGKILL);
    waitpid(child, &st, 0);
    return -1;
  };
  PingPongResult r;
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(spec.samples));
  {
    auto popts = dds::participant_options(s, "ping");
    popts.identity = "plant";  // the ping writes measurements
    dds::Participant p(popts);
    auto out = p.writer<msg::Measurements>(dds::topic_name<msg::Measurements>(s.drive), dds::TopicClass::Loop);
    auto in = p.reader<msg::InverterCommand>(dds::topic_name<msg::InverterCommand>(s.drive), dds::TopicClass::Loop);
    if (!dds::wait_matched({{[&] { return out.matched(); }, 1}, {[&] { return in.matched(); }, 1}}, 20s)) {
      reap_child(true);
      throw CommandFailure(1, "bench: ping-pong peers did not match");
    }
    std::this_thread::sleep_for(200ms);  // let discovery settle on both sides
    constexpr auto give_up = 5s;  // no answer at all: the pong is gone
    msg::Measurements m;
    if (spec.receive == Receive::Listener) {
      // Both ends in callbacks: the answer's callback writes the next ping.
      std::mutex mu;
      std::condition_variable cv;
      std::uint64_t k = 0;
      bool done = false;
      Clock::time_point t0, last_write;
      auto send = [&](std::uint64_t seq) {  // mu held
        m.header(dds::make_header(seq, 0, 0.0));
        last_write = Clock::now();
        out.write(m);
      };
      dds::DataCallback callback(in.raw(), [&, c = msg::InverterCommand{}]() mutable {
        std::lock_guard lock(mu);
        while (in.take(c)) {
          if (done || c.header().seq() != k) continue;  // stale answer of a resend
          rtt.push_back(us_since(t0));
          if (++k == static_cast<std::uint64_t>(spec.samples)) {
            done = true;
            cv.notify_all();
            continue;
          }
          t0 = Clock::now();
          send(k);
        }
      });
      std::unique_lock lock(mu);
      t0 = Clock::now();
      send(0);
      auto progress = Clock::now();
      std::uint64_t seen = 0;
      while (!done) {
        cv.wait_for(lock, spec.resend ? spec.resend_after : std::chrono::microseconds(100ms));
        if (done) break;
        if (k != seen) {
          seen = k;
          progress = Clock::now();
        }
        if (Clock::now() - progress > give_up) break;
        if (spec.resend && Clock::now() - last_write >= spec.resend_after) {
          send(k);
          ++r.resends;
        }
      }
      lock.unlock();
      std::this_thread::sleep_for(10ms);  // a callback still running ends before `callback` goes
    } else {
      std::unique_ptr<dds::ReaderWaitSet> ws;
      if (spec.receive == Receive::WaitSet) ws = std::make_unique<dds::ReaderWaitSet>(in.raw());
      msg::InverterCommand c;
      for (int k = 0; k < spec.samples; ++k) {
        const auto seq = static_cast<std::uint64_t>(k);
        m.header(dds::make_header(seq, 0, 0.0));
        const auto t0 = Clock::now();
        auto last_write = t0;
        out.write(m);
        bool got = false;
        while (!got && Clock::now() - t0 < give_up) {
          while (in.take(c))
            if (c.header().seq() == seq) got = true;  // older answers (resends) are dropped
          if (got) break;
          if (spec.resend && Clock::now() - last_write >= spec.resend_after) {
            last_write = Clock::now();
            out.write(m);
            ++r.resends;
            continue;
          }
          const auto wait = spec.resend ? spec.resend_after - (Clock::now() - last_write) : std::chrono::nanoseconds(100ms);
          wait_for(in, ws.get(), std::max<std::chrono::nanoseconds>(wait, 1us));
        }
        if (!got) break;
        rtt.push_back(us_since(t0));
      }
    }
    m.header(dds::make_header(kStop, 0, 0.0));
    for (int i = 0; i < 5; ++i) {
      out.write(m);
      std::this_thread::sleep_for(5ms);
    }
    out.wait_for_acknowledgments(1s);
  }
  const int rc = reap_child(false);
  r.samples = static_cast<int>(rtt.size());
  r.p50_us = percentile(rtt, 0.50);
  r.p99_us = percentile(rtt, 0.99);
  r.max_us = rtt.empty() ? 0 : *std::max_element(rtt.begin(), rtt.end());
  for (double x : rtt) r.mean_us += x / static_cast<double>(rtt.size());
  if (rc != 0 && r.samples < spec.samples) throw CommandFailure(1, "bench: ping-pong stopped after " + std::to_string(r.samples) + " round trips");
  return r;
}

}  // namespace drivebench::cli
