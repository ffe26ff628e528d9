// Participant ids and killed processes (components/common/dds, ParticipantIdLease).
// Fast DDS 2.9.1 gives a new participant the lowest free id and so the
// shared-memory port of a participant that was SIGKILLed; it removes that
// zombie port and creates it anew, while live peers keep writing into the
// removed segment. A restarted controller then never matched its peers
// ("topics not matched within 20 s", fault test of a killed controller).
// Domain 134.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/participant.hpp"
#include "drivebench/dds/topics.hpp"
#include "process.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

constexpr int kDomain = 134;

/// /dev/shm/fastrtps_port<P> of participant `id` (default port parameters; d1 metatraffic, d3 user).
std::string port_file(int id, bool user) { return "/dev/shm/fastrtps_port" + std::to_string(7400 + 250 * kDomain + (user ? 11 : 10) + 2 * id); }

/// Removes what earlier runs left on this test domain: Fast DDS port files and our lock files.
void clean_domain() {
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    const bool lock = n.rfind("drivebench-participant-" + std::to_string(kDomain) + "-", 0) == 0;
    bool port = false;
    for (int id = 0; id < 120 && !port; ++id) port = e.path().string().rfind(port_file(id, false), 0) == 0 || e.path().string().rfind(port_file(id, true), 0) == 0;
    if (lock || port) fs::remove(e.path());
  }
}

void touch(const std::string& f) { std::ofstream(f) << ""; }

}  // namespace

TEST(ParticipantIdLease, SkipsIdsWithPortFilesAndIdsLeasedByOthers) {
  clean_domain();
  touch(port_file(0, false));  // a killed participant's metatraffic port
  touch(port_file(1, true));   // and another's user port
  bus::fdds::DomainParticipantQos q;
  auto a = std::make_unique<bus::ParticipantIdLease>(q, kDomain);
  EXPECT_EQ(a->id(), 2);
  EXPECT_EQ(q.wire_protocol().participant_id, 2);
  bus::fdds::DomainParticipantQos q2;
  bus::ParticipantIdLease b(q2, kDomain);
  EXPECT_EQ(b.id(), 3) << "id 2 is leased";
  a.reset();
  bus::fdds::DomainParticipantQos q3;
  bus::ParticipantIdLease c(q3, kDomain);
  EXPECT_EQ(c.id(), 2) << "a released lease (no port files) is free again";
  // An id set by a profile, or a participant without shared memory, is left alone.
  bus::fdds::DomainParticipantQos fixed;
  fixed.wire_protocol().participant_id = 7;
  EXPECT_EQ(bus::ParticipantIdLease(fixed, kDomain).id(), -1);
  EXPECT_EQ(fixed.wire_protocol().participant_id, 7);
  bus::fdds::DomainParticipantQos udp;
  udp.transport().use_builtin_transports = false;
  EXPECT_EQ(bus::ParticipantIdLease(udp, kDomain).id(), -1);
  EXPECT_EQ(udp.wire_protocol().participant_id, -1);
  clean_domain();
}

// A writer in this process, a reader in another process that is SIGKILLed,
// then a new reader process: the new one receives the samples. On the 2-core
// VM the second reader heard the writer after 0.3 s with the lease and after
// 3.6-4.7 s without it (three runs each; the writer's peers recover from the
// stale port after a few seconds here). The restarted controller of the fault
// test did not match within 20 s once; this test does not reproduce that.
TEST(ParticipantIdLease, AReaderStartedAfterAKilledOneReceives) {
  clean_domain();
  config::ScenarioConfig s = config::load_scenario(source("config/scenarios/vf-speed-steps.yaml"));
  s.domain = kDomain;
  s.qos.file = source("config/qos/drivebench.xml");
  bus::Participant plant(bus::participant_options(s, "plant"));
  auto w = plant.writer<msg::Measurements>(bus::topic_name<msg::Measurements>(s.drive), bus::TopicClass::Loop);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    msg::Measurements m;
    for (std::uint64_t k = 0; !stop; ++k) {
      m.header().seq(k);
      w.write(m);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string dir = temp_dir("participant-id");
  auto echo = [&](const std::string& name) {
    return std::make_unique<Background>(std::vector<std::string>{bin("drivebench"), "topic", "echo", "measurements", "--rate", "20", "--domain",
                                                                 std::to_string(kDomain), "--timeout", "60"},
                                        dir + "/" + name + ".out");
  };
  auto received = [](const Background& b, double limit_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    while (std::chrono::steady_clock::now() < end) {
      if (b.output().find("---\n") != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  };
  auto first = echo("first");
  ASSERT_TRUE(received(*first, 30)) << first->output();
  ::kill(first->pid, SIGKILL);
  first->wait(10);
  auto second = echo("second");
  EXPECT_TRUE(received(*second, 20)) << "the reader started after the killed one hears nothing:\n" << second->output();
  kill(second->pid, SIGINT);
  second->wait(10);
  stop = true;
  writer.join();
  clean_domain();
}
