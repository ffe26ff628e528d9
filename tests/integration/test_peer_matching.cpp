// The start-up contract of the loop topics (components/common/dds): a writer
// counts only the drive's own readers, each known by the participant that
// published the node's status. A monitor's reader (topic echo, a webmon) must
// not stand in for a reader of the drive that is still being discovered: the
// plant would then write step 0 of a volatile lockstep topic before that
// reader was matched, and the bench would wait for it forever (seen with a
// `topic echo measurements` started together with a lockstep bench).
// In one process, on domain 133, three participants.
#include <gtest/gtest.h>

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <regex>
#include <signal.h>
#include <thread>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/dds/topic_registry.hpp"
#include "drivebench/dds/topics.hpp"
#include "process.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using namespace drivebench::testing;

namespace {

bool eventually(const std::function<bool()>& ok, double limit_s = 30) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ok();
}

}  // namespace

TEST(PeerMatching, AMonitorsReaderDoesNotCountAsOneOfTheDrivesReaders) {
  ::setenv("DRIVEBENCH_PEERS", "controller", 1);  // the drive: plant and controller
  config::ScenarioConfig s = config::load_scenario(source("config/scenarios/vf-speed-steps.yaml"));
  s.domain = 133;
  s.qos.file = source("config/qos/drivebench.xml");
  const std::string topic = bus::topic_name<msg::Measurements>(s.drive);
  ASSERT_EQ(bus::expected_readers("measurements", bus::present_nodes()), 1);

  bus::Participant plant(bus::participant_options(s, "plant"));
  bus::PeerWatch peers(plant, s);
  auto meas_w = plant.writer<msg::Measurements>(topic, bus::TopicClass::Loop);
  const auto [drive_readers, wanted] = bus::writer_match(meas_w, peers);
  ASSERT_EQ(wanted, 1);

  // A monitor joins first: the writer matches its reader, but it is none of the drive's.
  bus::Participant monitor(bus::participant_options(s, "monitor"));
  auto monitor_r = monitor.reader<msg::Measurements>(topic, bus::TopicClass::Monitor);
  ASSERT_TRUE(eventually([&] { return meas_w.matched() == 1; }));
  EXPECT_EQ(meas_w.matched_participants().size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(drive_readers(), 0) << "a monitor's reader counted as the controller's";

  // The controller's participant says who it is (its status) and then its reader matches.
  bus::Participant controller(bus::participant_options(s, "controller"));
  bus::StatusReporter status(controller, s, "controller");
  status.publish(msg::ComponentState::STARTING);
  auto ctrl_r = controller.reader<msg::Measurements>(topic, bus::TopicClass::Loop);
  EXPECT_TRUE(eventually([&] { return drive_readers() == 1; })) << "matched " << meas_w.matched();
  EXPECT_EQ(meas_w.matched(), 2);
  ::unsetenv("DRIVEBENCH_PEERS");
}

// Tools take participant ids one after the other from a host-wide counter
// (dds::next_tool_participant_id), in 60-109: a tool must not take the id, and
// the shared-memory port, of a participant that just left (docs/faults.md).
// Also across processes: a forked child continues the counter.
TEST(ToolParticipantIds, ConsecutiveToolsOfThisHostTakeConsecutiveIds) {
  const int a = bus::next_tool_participant_id();
  const int b = bus::next_tool_participant_id();
  for (int id : {a, b}) {
    EXPECT_GE(id, 60);
    EXPECT_LE(id, 109);
  }
  // Other processes of the suite may take ids in between: b follows a, or comes later.
  EXPECT_NE(a, b);
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int id = bus::next_tool_participant_id();
    _exit(write(pipefd[1], &id, sizeof id) == sizeof id ? 0 : 1);
  }
  int c = -1;
  ASSERT_EQ(read(pipefd[0], &c, sizeof c), static_cast<ssize_t>(sizeof c));
  waitpid(child, nullptr, 0);
  close(pipefd[0]);
  close(pipefd[1]);
  EXPECT_NE(c, b) << "the child took the id the parent just took";
  EXPECT_NE(c, a);
  // And a tool's participant takes the next one.
  EXPECT_NE(bus::tool_participant("drive0/t", 133, "", "monitor").participant_id, c) << "the next tool took the child's id again";
}

namespace {

// The shared-memory port files of participant `id` on `domain` (default port parameters).
std::vector<std::string> port_files(int domain, int id) {
  const eprosima::fastrtps::rtps::PortParameters p;
  const auto base = p.portBase + p.domainIDGain * domain + p.participantIDGain * id;
  return {"/dev/shm/fastrtps_port" + std::to_string(base + p.offsetd1), "/dev/shm/fastrtps_port" + std::to_string(base + p.offsetd3)};
}

bool all_exist(const std::vector<std::string>& files) {
  for (const auto& f : files)
    if (!std::filesystem::exists(f)) return false;
  return true;
}

}  // namespace

// A SIGKILLed component leaves its shared-memory ports behind, and Fast DDS
// 2.9.1 would give its id to the next participant (the lowest free UDP port):
// the restarted component then heard nothing its old peers wrote (a restarted
// controller never saw the plant, FaultsController.KilledController...). A
// component's participant must take another id while those files are there,
// and the id of one that closed cleanly comes back. Domain 136.
TEST(ComponentParticipantIds, ANewParticipantDoesNotTakeTheIdOfAKilledOne) {
  constexpr int domain = 136;
  const std::string dir = temp_dir("component-ids");
  Background probe({bin("drivebench-security-probe"), "--domain", std::to_string(domain), "--component-id", "--qos",
                    source("config/qos/drivebench.xml")},
                   dir + "/probe.log");
  std::smatch m;
  std::string out;
  ASSERT_TRUE(eventually([&] {
    out = probe.output();
    return out.find("ready") != std::string::npos;
  })) << out;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("participant: created id=(-?[0-9]+)"))) << out;
  const int killed = std::stoi(m[1]);
  ASSERT_GE(killed, 0);
  ASSERT_LT(killed, bus::kFirstToolParticipantId);
  ASSERT_TRUE(all_exist(port_files(domain, killed))) << "no shared-memory port files for id " << killed;
  ::kill(probe.pid, SIGKILL);
  EXPECT_EQ(probe.wait(10), -1);
  ASSERT_TRUE(all_exist(port_files(domain, killed))) << "a killed participant's port files are gone: nothing left to avoid";

  auto options = bus::tool_participant("drive0/next", domain, source("config/qos/drivebench.xml"), "monitor");
  options.participant_id = -1;
  int next = -1;
  {
    bus::Participant p(options);
    next = p.options().participant_id;
    EXPECT_GE(next, 0);
    EXPECT_NE(next, killed) << "the new participant took the killed one's id and its shared-memory ports";
    EXPECT_TRUE(all_exist(port_files(domain, next)));
  }
  // Closed cleanly: its files are gone and its id is free for the next one.
  EXPECT_FALSE(all_exist(port_files(domain, next)));
  bus::Participant again(options);
  EXPECT_EQ(again.options().participant_id, next);
  for (const auto& f : port_files(domain, killed)) {
    std::filesystem::remove(f);  // the killed probe's leftovers: later runs of this test start clean
    std::filesystem::remove(f + "_el");
    std::filesystem::remove("/dev/shm/sem." + f.substr(std::string("/dev/shm/").size()) + "_mutex");
  }
}
