// The lockstep receive path (dds/reader_wakeup.hpp): steps run on whichever
// thread delivered the last missing input, one thread at a time, in order,
// and a delivery racing with the end of another thread's pass is not lost.
// In one process, on domain 134.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <chrono>
#include <thread>
#include <vector>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/reader_wakeup.hpp"
#include "drivebench/dds/topics.hpp"
#include "in_process_dds.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using namespace drivebench::testing;
using Step = bus::LockstepTrigger::Step;
using End = bus::LockstepTrigger::End;

namespace {

config::ScenarioConfig scenario() { return in_process_scenario(134); }

bus::ParticipantOptions options(const config::ScenarioConfig& s, const std::string& name) { return bus::participant_options(s, name); }

// Never calls watch: a kick lost between two threads would hang the run (and
// fail the test on its ctest timeout) instead of being rescued by the watch's
// periodic kick.
constexpr std::chrono::milliseconds kNoPeriodicKick{std::chrono::hours(1)};

}  // namespace

TEST(LockstepTrigger, KicksFromManyThreadsRunEveryStepOnceInOrderAndLoseNone) {
  const auto s = scenario();
  bus::Participant p(options(s, "trigger"));
  constexpr std::uint64_t kSteps = 200000;
  std::atomic<std::uint64_t> available{0};
  std::atomic<int> inside{0};
  std::atomic<int> overlaps{0};
  std::uint64_t done = 0;  // only the stepping thread touches it
  bus::LockstepTrigger trigger(p, [&] {
    if (inside.fetch_add(1) != 0) overlaps.fetch_add(1);
    Step r = Step::Waiting;
    if (done == kSteps) r = Step::Finished;
    else if (done < available.load()) {
      ++done;
      r = Step::Stepped;
    }
    inside.fetch_sub(1);
    return r;
  });
  // Four "receive threads", each delivering a quarter of the inputs and
  // kicking after every one, as DataCallback does.
  std::vector<std::thread> producers;
  for (int t = 0; t < 4; ++t)
    producers.emplace_back([&] {
      for (std::uint64_t i = 0; i < kSteps / 4; ++i) {
        available.fetch_add(1);
        trigger.kick();
      }
    });
  int watched = 0;
  const End end = trigger.run(
      [&](std::chrono::nanoseconds) {
        ++watched;
        return false;
      },
      kNoPeriodicKick);
  for (auto& t : producers) t.join();
  EXPECT_EQ(end, End::Finished);
  EXPECT_EQ(done, kSteps);
  EXPECT_EQ(trigger.steps(), kSteps);
  EXPECT_EQ(overlaps.load(), 0) << "two threads stepped at once";
  EXPECT_EQ(watched, 0);
}

TEST(LockstepTrigger, AWatchEndsAStalledRunAndNoStepRunsAfterIt) {
  const auto s = scenario();
  bus::Participant p(options(s, "trigger"));
  std::atomic<int> calls{0};
  bus::LockstepTrigger trigger(p, [&] {
    calls.fetch_add(1);
    return Step::Waiting;
  });
  const End end = trigger.run([](std::chrono::nanoseconds idle) { return idle >= std::chrono::milliseconds(100); },
                              std::chrono::milliseconds(5));
  EXPECT_EQ(end, End::Stopped);
  EXPECT_EQ(trigger.steps(), 0u);
  const int after_run = calls.load();
  EXPECT_GE(after_run, 2) << "the watching thread kicks while it waits";
  trigger.kick();
  trigger.kick();
  EXPECT_EQ(calls.load(), after_run) << "a step ran after run() returned";
}

// Plant and controller in miniature: measurement k -> command k -> measurement
// k+1, each side stepping from its reader's data callback over the lockstep QoS.
TEST(LockstepTrigger, APingPongOverFastDdsStepsFromTheDataCallbacks) {
  const auto s = scenario();
  const std::string meas_topic = bus::topic_name<msg::Measurements>("trigger_test");
  const std::string cmd_topic = bus::topic_name<msg::InverterCommand>("trigger_test");
  bus::Participant plant(options(s, "plant"));
  bus::Participant controller(options(s, "controller"));
  auto meas_w = plant.writer<msg::Measurements>(meas_topic, bus::TopicClass::Loop);
  auto cmd_r = plant.reader<msg::InverterCommand>(cmd_topic, bus::TopicClass::Loop);
  auto meas_r = controller.reader<msg::Measurements>(meas_topic, bus::TopicClass::Loop);
  auto cmd_w = controller.writer<msg::InverterCommand>(cmd_topic, bus::TopicClass::Loop);
  ASSERT_TRUE(bus::wait_matched({{[&] { return meas_w.matched(); }, 1}, {[&] { return cmd_w.matched(); }, 1},
                                 {[&] { return meas_r.matched(); }, 1}, {[&] { return cmd_r.matched(); }, 1}},
                                std::chrono::seconds(30)));
  constexpr std::uint64_t kSteps = 3000;
  std::uint64_t plant_k = 0, controller_k = 0;
  std::uint64_t out_of_order = 0;
  auto measurement = [](std::uint64_t k) {
    msg::Measurements m;
    m.header(bus::make_header(k, k, static_cast<double>(k) * 1e-4));
    return m;
  };
  bus::LockstepTrigger controller_side(controller, [&] {
    if (controller_k == kSteps) return Step::Finished;
    if (!meas_r.seq_at_hand(controller_k)) return Step::Waiting;
    msg::Measurements m;
    if (!meas_r.take_seq(controller_k, m, std::chrono::nanoseconds(0))) ++out_of_order;
    msg::InverterCommand c;
    c.header(bus::make_header(controller_k, controller_k, m.header().sim_time()));
    cmd_w.write(c);
    ++controller_k;
    return Step::Stepped;
  });
  controller_side.wake_on(meas_r);
  bus::LockstepTrigger plant_side(plant, [&] {
    if (!cmd_r.seq_at_hand(plant_k)) return Step::Waiting;
    msg::InverterCommand c;
    if (!cmd_r.take_seq(plant_k, c, std::chrono::nanoseconds(0))) ++out_of_order;
    ++plant_k;
    if (plant_k == kSteps) return Step::Finished;
    meas_w.write(measurement(plant_k));
    return Step::Stepped;
  });
  plant_side.wake_on(cmd_r);
  std::thread controller_thread([&] {
    controller_side.run([](std::chrono::nanoseconds idle) { return idle >= std::chrono::seconds(60); });
  });
  meas_w.write(measurement(0));
  const End end = plant_side.run([](std::chrono::nanoseconds idle) { return idle >= std::chrono::seconds(60); });
  controller_thread.join();
  EXPECT_EQ(end, End::Finished);
  EXPECT_EQ(plant_k, kSteps);
  EXPECT_EQ(controller_k, kSteps);
  EXPECT_EQ(out_of_order, 0u);
}

TEST(LockstepReader, SeqAtHandKeepsTheSampleAndReportsAGap) {
  const auto s = scenario();
  const std::string topic = bus::topic_name<msg::Estimate>("reader_test");
  bus::Participant a(options(s, "a"));
  bus::Participant b(options(s, "b"));
  auto w = a.writer<msg::Estimate>(topic, bus::TopicClass::Loop);
  auto r = b.reader<msg::Estimate>(topic, bus::TopicClass::Loop);
  ASSERT_TRUE(bus::wait_matched({{[&] { return w.matched(); }, 1}, {[&] { return r.matched(); }, 1}}, std::chrono::seconds(30)));
  for (std::uint64_t k : {0u, 1u, 3u}) {
    msg::Estimate e;
    e.header(bus::make_header(k, k, 0.0));
    w.write(e);
  }
  ASSERT_TRUE(w.wait_for_acknowledgments(std::chrono::seconds(10)));
  EXPECT_TRUE(r.seq_at_hand(1)) << "sample 1 arrived";  // discards 0
  EXPECT_TRUE(r.seq_at_hand(1)) << "and stays at hand until taken";
  msg::Estimate got;
  ASSERT_TRUE(r.take_seq(1, got, std::chrono::nanoseconds(0)));
  EXPECT_EQ(got.header().seq(), 1u);
  bool gap = false;
  EXPECT_TRUE(r.seq_at_hand(2)) << "a newer sample settles step 2";
  EXPECT_FALSE(r.take_seq(2, got, std::chrono::nanoseconds(0), &gap));
  EXPECT_TRUE(gap);
  ASSERT_TRUE(r.take_seq(3, got, std::chrono::nanoseconds(0))) << "the newer sample was kept";
  EXPECT_EQ(got.header().seq(), 3u);
  EXPECT_FALSE(r.seq_at_hand(4));
}

TEST(LockstepTrigger, AStepThatThrowsEndsTheRunAndTheWatchingThreadGetsTheException) {
  const auto s = scenario();
  bus::Participant p(options(s, "trigger"));
  std::atomic<int> steps{0};
  bus::LockstepTrigger trigger(p, [&] {
    if (steps.fetch_add(1) == 5) throw std::runtime_error("step 5 failed");
    return Step::Stepped;
  });
  // Kicked from another thread, as a Fast DDS receive thread would: the
  // exception must not escape there (std::terminate) but reach run().
  std::thread receive([&] { trigger.kick(); });
  EXPECT_THROW(
      {
        try {
          trigger.run([](std::chrono::nanoseconds) { return false; });
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "step 5 failed");
          throw;
        }
      },
      std::runtime_error);
  receive.join();
  EXPECT_EQ(steps.load(), 6) << "no step after the one that threw";
}
