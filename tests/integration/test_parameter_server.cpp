// The parameter server's drain (dds/node_runtime.hpp): a tool that asks
// before the answers' writer has matched its reader still gets the answer,
// even when the component leaves right after answering (plant.end_run). In
// one process, intraprocess delivery off (the tool and the component are
// separate processes), on domain 143.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/topics.hpp"
#include "in_process_dds.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using namespace drivebench::testing;
using namespace std::chrono_literals;

TEST(ParameterServer, DrainWaitsUntilALateToolHasItsAnswer) {
  ASSERT_TRUE(intraprocess_delivery_off());
  const config::ScenarioConfig s = in_process_scenario(143);

  auto component = std::make_unique<bus::Participant>(bus::participant_options(s, "plant"));
  auto server = std::make_unique<bus::ParameterServer>(*component, s, "plant");
  bus::Participant tool(bus::participant_options(s, "param"));
  // The tool's request path only: its answer reader comes later.
  auto requests = tool.writer<msg::ParameterRequest>(bus::topic_name<msg::ParameterRequest>(s.drive), bus::TopicClass::Request);
  ASSERT_TRUE(bus::wait_matched({{[&] { return requests.matched(); }, 1}}, 10s));
  msg::ParameterRequest req;
  req.request_id(42);
  req.run_id(bus::choose_run_id());  // the component's run (one process here)
  req.node("plant");
  req.name("end_run");
  req.value(1.0);
  ASSERT_TRUE(requests.write(req));
  bool answered = false;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!answered && std::chrono::steady_clock::now() < deadline) {
    server->poll([&](const std::string&, double) { answered = true; return core::ParameterResult{true, 1.0, ""}; }, [] { return std::vector<std::pair<std::string, double>>{}; });
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(answered);

  std::atomic<bool> drained{false};
  std::thread leaving([&] {
    server->drain(20s);
    drained = true;
  });
  // The answer has nowhere to go yet, so the component must not leave.
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(drained.load()) << "drain returned before the tool's answer reader existed";
  auto answers = tool.reader<msg::ParameterAck>(bus::topic_name<msg::ParameterAck>(s.drive), bus::TopicClass::Event);
  leaving.join();
  // The component leaves at once.
  server.reset();
  component.reset();
  msg::ParameterAck ack;
  ASSERT_TRUE(answers.take(ack)) << "the answer was lost with the component";
  EXPECT_EQ(ack.request_id(), 42u);
  EXPECT_TRUE(ack.accepted());
}
