// Issue 8: the lockstep loop across two "hosts" -- two network namespaces
// joined by a veth pair -- over UDPv4 only, with a Fast DDS discovery server,
// as described by deploy/two-hosts.yaml and docs/deployment.md.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

const std::string kDiscoveryServer = "/usr/bin/fast-discovery-server";

std::string ip_binary() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
    if (std::filesystem::exists(p)) return p;
  return {};
}

/// Two namespaces "db-a-PID" (10.77.0.1) and "db-b-PID" (10.77.0.2) joined by
/// a veth pair; the addresses exist only inside them, so no traffic can leave.
/// Deleting a namespace deletes its veth end, and with it the pair.
struct TwoHosts {
  std::string ip = ip_binary();
  std::string a = "db-a-" + std::to_string(getpid()), b = "db-b-" + std::to_string(getpid());
  std::string va = "dba" + std::to_string(getpid()), vb = "dbb" + std::to_string(getpid());
  std::string error;  ///< why set-up failed (empty: ready)
  bool created_a = false, created_b = false;

  TwoHosts() {
    if (ip.empty()) {
      error = "iproute2 'ip' not found";
      return;
    }
    // A namespace left over by a killed earlier run of this PID would block ours.
    run({"netns", "del", a});
    run({"netns", "del", b});
    if (auto r = run({"netns", "add", a}); r.exit_code != 0) {
      error = "'ip netns add' is not permitted here: " + r.output;
      return;
    }
    created_a = true;
    if (auto r = run({"netns", "add", b}); r.exit_code != 0) {
      error = "'ip netns add' (second) failed: " + r.output;
      return;
    }
    created_b = true;
    const std::vector<std::vector<std::string>> steps = {
        {"link", "add", va, "type", "veth", "peer", "name", vb},
        {"link", "set", va, "netns", a},
        {"link", "set", vb, "netns", b},
        {"-n", a, "addr", "add", "10.77.0.1/24", "dev", va},
        {"-n", b, "addr", "add", "10.77.0.2/24", "dev", vb},
        {"-n", a, "link", "set", "lo", "up"},
        {"-n", b, "link", "set", "lo", "up"},
        // No IPv6 on the link: its neighbour discovery would be the only multicast there.
        {"netns", "exec", a, "sysctl", "-qw", "net.ipv6.conf." + va + ".disable_ipv6=1"},
        {"netns", "exec", b, "sysctl", "-qw", "net.ipv6.conf." + vb + ".disable_ipv6=1"},
        {"-n", a, "link", "set", va, "up"},
        {"-n", b, "link", "set", vb, "up"},
    };
    for (const auto& s : steps) {
      if (auto r = run(s); r.exit_code != 0) {
        std::string cmd;
        for (const auto& w : s) cmd += " " + w;
        error = "ip" + cmd + ": " + r.output;
        return;
      }
    }
  }
  ~TwoHosts() {
    if (created_a) run({"netns", "del", a});
    if (created_b) run({"netns", "del", b});
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  ProcessResult run(std::vector<std::string> args) const {
    args.insert(args.begin(), ip);
    return run_process(args);
  }
  /// argv that runs `cmd` inside namespace `ns`.
  std::vector<std::string> in(const std::string& ns, std::vector<std::string> cmd) const {
    cmd.insert(cmd.begin(), {ip, "netns", "exec", ns});
    return cmd;
  }
  /// One counter of /sys/class/net/DEV/statistics, read inside the namespace.
  std::uint64_t counter(const std::string& ns, const std::string& dev, const std::string& name) const {
    const auto r = run({"netns", "exec", ns, "cat", "/sys/class/net/" + dev + "/statistics/" + name});
    if (r.exit_code != 0) throw std::runtime_error("cannot read " + name + " of " + dev + " in " + ns + ": " + r.output);
    return std::stoull(r.output);
  }
};

/// The default scenario, 0.5 s, with absolute paths and the UDP client profiles.
std::string udp_scenario(const std::string& dir) {
  std::string text = read_file(source("config/scenarios/vf-speed-steps.yaml"));
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"duration: 6.0", "duration: 0.5"},
      {"motor: ../motors/thesis-classic.yaml", "motor: " + source("config/motors/thesis-classic.yaml")},
      {"file: ../qos/drivebench.xml", "file: " + source("config/qos/drivebench-udp.xml") + "\n  participant: udp.client"},
  };
  for (const auto& [from, to] : edits) {
    const auto pos = text.find(from);
    if (pos == std::string::npos) throw std::runtime_error("udp_scenario: '" + from + "' not in the default scenario");
    text.replace(pos, from.size(), to);
  }
  const std::string path = dir + "/two-hosts.yaml";
  write_file(path, text);
  return path;
}

}  // namespace

// Plant and loadgen (with the discovery server) on host A, estimator,
// controller and logger on host B, UDPv4 only, no shared memory, no
// data-sharing, no multicast: the recorded loop is the in-process sim bit for
// bit, no seq is missing, and the loop samples really crossed the veth link.
TEST(MultiHost, TwoNamespacesOverUdpEqualSingleHost) {
  if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root (euid " << geteuid() << ")";
  TwoHosts hosts;
  if (!hosts.error.empty() && !hosts.created_a) GTEST_SKIP() << hosts.error;
  ASSERT_TRUE(hosts.error.empty()) << hosts.error;
  ASSERT_TRUE(std::filesystem::exists(kDiscoveryServer)) << kDiscoveryServer << " missing (Debian package fastdds-tools)";

  const std::string dir = temp_dir("multihost");
  const std::string scen = udp_scenario(dir);
  const std::uint64_t steps = 5000;
  const std::uint64_t rx_a0 = hosts.counter(hosts.a, hosts.va, "rx_packets");
  const std::uint64_t rx_b0 = hosts.counter(hosts.b, hosts.vb, "rx_packets");

  // Declared after `hosts`, so every process is killed (if still running)
  // before the namespaces are deleted, also when an assertion fails.
  Background server(hosts.in(hosts.a, {kDiscoveryServer, "-i", "0", "-l", "10.77.0.1", "-p", "11811"}), dir + "/discovery-server.log");
  const std::vector<std::string> env{"DRIVEBENCH_PEERS=estimator,controller,loadgen,logger",
                                     "DRIVEBENCH_DOMAIN=" + std::to_string(100 + getpid() % 100)};
  std::vector<std::unique_ptr<Background>> procs;
  auto start = [&](const std::string& ns, const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> cmd{bin("drivebench-" + name), "--config", scen, "--ready-timeout", "30"};
    cmd.insert(cmd.end(), extra.begin(), extra.end());
    procs.push_back(std::make_unique<Background>(hosts.in(ns, cmd), dir + "/" + name + ".log", env));
    return procs.back().get();
  };
  std::vector<std::pair<std::string, Background*>> named = {
      {"logger", start(hosts.b, "logger", {"--out", dir + "/run.h5"})},
      {"estimator", start(hosts.b, "estimator")},
      {"controller", start(hosts.b, "controller")},
      {"loadgen", start(hosts.a, "loadgen")},
      {"plant", start(hosts.a, "plant")},
  };
  // The plant ends the scenario; the others finish up to its last step and exit.
  for (auto it = named.rbegin(); it != named.rend(); ++it) {
    const auto& [name, p] = *it;
    const int rc = p->wait(45.0);
    ASSERT_EQ(rc, 0) << name << " failed or hung; its log:\n" << p->output() << "\ndiscovery server:\n" << server.output();
  }

  // Every loop sample between the hosts went over the veth (the only link),
  // and none of it as multicast: A receives at least the inverter command of
  // each step, B at least the measurements and plant truth of each step.
  EXPECT_GE(hosts.counter(hosts.a, hosts.va, "rx_packets") - rx_a0, steps);
  EXPECT_GE(hosts.counter(hosts.b, hosts.vb, "rx_packets") - rx_b0, 2 * steps);
  EXPECT_EQ(hosts.counter(hosts.a, hosts.va, "multicast"), 0u);
  EXPECT_EQ(hosts.counter(hosts.b, hosts.vb, "multicast"), 0u);

  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;  // 0.5 s is too short for the criteria windows

  expect_identical_loop_tables(dir + "/run.h5", dir + "/sim.h5", steps);
}
