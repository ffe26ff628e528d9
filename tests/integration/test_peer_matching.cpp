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

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <regex>
#include <set>
#include <thread>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/dds/topic_registry.hpp"
#include "drivebench/dds/topics.hpp"
#include "in_process_dds.hpp"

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
  const config::ScenarioConfig s = in_process_scenario(133);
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
  // And a tool's participant takes a tool id, after the child's.
  const auto tool = bus::tool_participant("drive0/t", 133, source("config/qos/drivebench.xml"), "monitor");
  EXPECT_EQ(tool.participant_id, bus::kToolParticipantId);
  const int taken = bus::Participant(tool).options().participant_id;
  EXPECT_GE(taken, bus::kToolParticipantIds.first);
  EXPECT_LT(taken, bus::kToolParticipantIds.first + bus::kToolParticipantIds.count);
  EXPECT_NE(taken, c) << "the next tool took the child's id again";
}

namespace {

// The shared-memory port files of participant `id` on `domain` (default port parameters).
std::vector<std::string> port_files(int domain, int id) {
  const auto [meta, user] = bus::participant_ports(eprosima::fastrtps::rtps::PortParameters{}, domain, id);
  return {bus::shared_memory_port_file(meta), bus::shared_memory_port_file(user)};
}

// Sets the host's tool-id counter (dds::next_tool_participant_id) so that the next tool starts at `id`.
void rewind_tool_counter(int id) {
  const auto n = static_cast<std::uint32_t>(id - bus::kToolParticipantIds.first);
  std::FILE* f = std::fopen(bus::kToolParticipantIdCounter, "r+b");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(std::fwrite(&n, sizeof n, 1, f), 1u);
  std::fclose(f);
}

bool all_exist(const std::vector<std::string>& files) {
  for (const auto& f : files)
    if (!std::filesystem::exists(f)) return false;
  return true;
}

}  // namespace

// A SIGKILLed participant leaves its shared-memory ports behind as zombies,
// and Fast DDS 2.9.1 would give its id to the next participant (the lowest
// free UDP port), re-creating the ports under the live peers that still map
// them: the restarted component then heard nothing (a restarted controller
// never saw the plant, FaultsController.KilledController...). A new
// participant must take another id while a live process maps such a port, a
// component's and a tool's alike; the id of one that closed cleanly is free at
// once, and a zombie's once nobody maps it. Domain 136.
TEST(ComponentParticipantIds, ANewParticipantDoesNotTakeTheIdOfAKilledOne) {
  constexpr int domain = 136;
  const std::string dir = temp_dir("component-ids");
  const std::string qos = source("config/qos/drivebench.xml");
  auto options = bus::tool_participant("drive0/peer", domain, qos, "monitor");
  options.participant_id = bus::kComponentParticipantId;
  auto peer = std::make_unique<bus::Participant>(options);  // the killed one's peer, as the plant is the controller's
  const int peer_id = peer->options().participant_id;
  ASSERT_GE(peer_id, 0);
  const auto peer_maps = [](int id) {
    return eventually([&] { return read_file("/proc/self/maps").find(port_files(domain, id)[0]) != std::string::npos; });
  };
  // A probe process, SIGKILLed once the peer has mapped its port; returns its id.
  const auto start_and_kill_probe = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> argv{bin("drivebench-security-probe"), "--domain", std::to_string(domain), "--qos", qos};
    argv.insert(argv.end(), extra.begin(), extra.end());
    Background probe(argv, dir + "/" + name + ".log");
    std::smatch m;
    std::string out;
    EXPECT_TRUE(eventually([&] {
      out = probe.output();
      return out.find("ready") != std::string::npos;
    })) << out;
    if (!std::regex_search(out, m, std::regex("participant: created id=(-?[0-9]+)"))) {
      ADD_FAILURE() << out;
      return -1;
    }
    const int id = std::stoi(m[1]);
    EXPECT_TRUE(all_exist(port_files(domain, id))) << "no shared-memory port files for id " << id;
    EXPECT_TRUE(peer_maps(id)) << "the peer never opened the port of id " << id;
    ::kill(probe.pid, SIGKILL);
    EXPECT_EQ(probe.wait(10), -1);
    EXPECT_TRUE(all_exist(port_files(domain, id))) << "a killed participant's port files are gone: nothing left to avoid";
    return id;
  };

  const int killed = start_and_kill_probe("component", {"--component-id"});
  ASSERT_GE(killed, 0);
  ASSERT_LT(killed, bus::kComponentParticipantIds.count);
  ASSERT_NE(killed, peer_id);
  options.name = "drive0/next";
  int next = -1;
  {
    bus::Participant p(options);
    next = p.options().participant_id;
    EXPECT_GE(next, 0);
    EXPECT_NE(next, killed) << "the new participant took the killed one's id, whose port its peer still maps";
    EXPECT_TRUE(peer_maps(next));
  }
  // Closed cleanly (its peer maps its port): Fast DDS opens that port again as it is, so the id is free.
  EXPECT_EQ(bus::Participant(options).options().participant_id, next);

  // A tool killed beside the peer: the next tool skips its id, even when the
  // host's counter comes round to it (after 50 tools: a long-lived bench).
  const int killed_tool = start_and_kill_probe("tool", {});
  ASSERT_GE(killed_tool, bus::kToolParticipantIds.first);
  rewind_tool_counter(killed_tool);
  EXPECT_EQ(bus::next_tool_participant_id(), killed_tool);
  rewind_tool_counter(killed_tool);
  const auto tool = bus::tool_participant("drive0/tool", domain, qos, "monitor");
  const int after = bus::Participant(tool).options().participant_id;
  EXPECT_NE(after, killed_tool) << "a tool took the id of a killed one, whose port the peer still maps";
  EXPECT_GE(after, bus::kToolParticipantIds.first);

  // The peer closes: no process maps the zombies now, and their ids come back.
  peer.reset();
  bus::Participant a(options), b(options);
  EXPECT_EQ((std::set<int>{a.options().participant_id, b.options().participant_id}), (std::set<int>{peer_id, killed}))
      << "a zombie that no process maps should not hold its id for ever";
  rewind_tool_counter(killed_tool);
  EXPECT_EQ(bus::Participant(tool).options().participant_id, killed_tool);
}

// A lab's own profile may leave UDP out (shared memory only). Such a
// participant binds no UDP port, so only its shared-memory port locks say that
// its id is taken; two in one process with one id made Fast DDS 2.9.1 fail the
// second and crash at the first's close (seen in drivebench-composite).
// Domain 137.
TEST(ComponentParticipantIds, ParticipantsWithoutUdpTakeDistinctIds) {
  constexpr int domain = 137;
  // drivebench.xml's participant lists its own transports: keep the shared-memory one only.
  std::string xml = read_file(source("config/qos/drivebench.xml"));
  const auto at = xml.find("<participant profile_name=\"drivebench.participant\">");
  ASSERT_NE(at, std::string::npos);
  const std::string udp = "<transport_id>drivebench.udpv4</transport_id>";
  const auto udp_at = xml.find(udp, at);
  ASSERT_NE(udp_at, std::string::npos);
  ASSERT_LT(udp_at, xml.find("</participant>", at));
  xml.erase(udp_at, udp.size());
  const std::string qos = temp_dir("ids-without-udp") + "/shm-only.xml";
  write_file(qos, xml);
  auto options = bus::tool_participant("drive0/first", domain, qos, "monitor");
  options.participant_id = bus::kComponentParticipantId;
  bus::Participant first(options);
  options.name = "drive0/second";
  std::unique_ptr<bus::Participant> second;
  ASSERT_NO_THROW(second = std::make_unique<bus::Participant>(options));
  EXPECT_GE(first.options().participant_id, 0);
  EXPECT_NE(first.options().participant_id, second->options().participant_id);
  // Both really use shared memory only: the ports they hold are shared-memory files.
  for (const auto* p : {&first, second.get()})
    EXPECT_TRUE(all_exist(port_files(domain, p->options().participant_id))) << p->options().participant_id;
}
