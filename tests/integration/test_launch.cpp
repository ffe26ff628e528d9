// `drivebench launch MANIFEST [--host NAME]` (start and supervise one
// host's part of a deployment) and `drivebench deploy systemd` (its units).
// DDS domains 95..99 (reserved for these tests).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

std::string manifest(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name + ".yaml";
  write_file(path, text);
  return path;
}

}  // namespace

// The five components on one host, shared memory, simple discovery: the run
// launch supervises ends on its own, every exit is 0, and the recorded loop is
// the in-process sim bit for bit.
TEST(Launch, OneHostLockstepRunEqualsSim) {
  const std::string dir = temp_dir("launch-one-host");
  const std::string scen = short_scenario(dir, "0.2");
  const std::string m = manifest(dir, "bench", "name: bench\nscenario: " + scen + "\ndomain: 95\ntransport: shm\nqos: " +
                                                   source("config/qos/drivebench.xml") +
                                                   "\nhosts:\n  bench:\n    components: [plant, estimator, controller, loadgen, logger]\n");
  const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/launch"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* c : {"plant", "estimator", "controller", "loadgen", "logger"}) {
    EXPECT_NE(r.output.find(std::string("launch: ") + c + " exited (exit code 0)"), std::string::npos) << c << "\n" << r.output;
  }
  // The plant is started last (it waits for its peers anyway).
  EXPECT_GT(r.output.find("started plant"), r.output.find("started logger")) << r.output;
  ASSERT_TRUE(fs::exists(dir + "/launch/profiles.xml"));
  // The generated participant keeps the base file's transports (its deeper shared memory).
  const std::string profiles = read_file(dir + "/launch/profiles.xml");
  const auto deployment = profiles.find("<participant profile_name=\"deployment.participant\">");
  ASSERT_NE(deployment, std::string::npos) << profiles;
  const std::string generated = profiles.substr(deployment, profiles.find("</participant>", deployment) - deployment);
  EXPECT_NE(generated.find("<transport_id>drivebench.shm</transport_id>"), std::string::npos) << generated;
  EXPECT_NE(generated.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos) << generated;
  // ... and announces every 0.5 s, as drivebench.xml's participants do.
  EXPECT_NE(generated.find("<leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>"), std::string::npos) << generated;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;
  expect_identical_loop_tables(dir + "/launch/run.h5", dir + "/sim.h5", 2000);
}

// UDP only and a discovery server on one host: launch starts
// /usr/bin/fast-discovery-server itself (its PID is the server's), the
// components find each other only through it, and launch stops it at the end.
TEST(Launch, DiscoveryServerStartedAndStoppedByLaunch) {
  if (!fs::exists("/usr/bin/fast-discovery-server")) GTEST_SKIP() << "/usr/bin/fast-discovery-server missing (fastdds-tools)";
  const std::string dir = temp_dir("launch-server");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string port = std::to_string(11800 + 96);
  const std::string m = manifest(dir, "server", "name: server\nscenario: " + scen + "\ndomain: 96\ntransport: udpv4\nqos: " +
                                                    source("config/qos/drivebench-udp.xml") +
                                                    "\ndiscovery: {kind: server, host: bench, address: 127.0.0.1, port: " + port +
                                                    ", id: 3}\nhosts:\n  bench:\n    components: [plant, estimator, controller, loadgen, logger]\n");
  const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/launch"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch pid;
  ASSERT_TRUE(std::regex_search(r.output, pid, std::regex("started discovery-server \\(pid ([0-9]+)"))) << r.output;
  // The server was stopped by launch (SIGTERM) once the components were done, and is gone.
  EXPECT_FALSE(fs::exists("/proc/" + pid[1].str())) << r.output;
  EXPECT_NE(r.output.find("discovery-server"), std::string::npos);
  const std::string profiles = read_file(dir + "/launch/profiles.xml");
  EXPECT_NE(profiles.find("<discoveryProtocol>CLIENT</discoveryProtocol>"), std::string::npos);
  EXPECT_NE(profiles.find("44.53.03.5f.45.50.52.4f.53.49.4d.41"), std::string::npos);  // prefix of -i 3
  EXPECT_NE(profiles.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;
  expect_identical_loop_tables(dir + "/launch/run.h5", dir + "/sim.h5", 1000);
}

// A failing process with restart: on-failure is restarted up to max_restarts
// times, every exit is reported with its code, one that recovers counts as
// done, and launch fails naming the one that never recovered.
TEST(Launch, RestartPolicyRestartsFailingComponentsAndReportsThem) {
  const std::string dir = temp_dir("launch-restart");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string m = manifest(
      dir, "restart",
      "name: restart\nscenario: " + scen + "\nqos: " + source("config/qos/drivebench.xml") + "\nhosts:\n  bench:\n    components:\n"
      "      flaky: {command: [/bin/sh, -c, 'echo start >> " + dir + "/flaky.starts; exit 3'], restart: on-failure, max_restarts: 2}\n"
      "      recovers: {command: [/bin/sh, -c, 'test -e " + dir + "/once && exit 0; touch " + dir + "/once; exit 4'], restart: on-failure}\n"
      "      once: {command: [/bin/sh, -c, 'exit 5']}\n");
  const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/launch"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  // flaky: started, restarted twice, then given up.
  EXPECT_EQ(count_of(read_file(dir + "/flaky.starts"), "start"), 3u) << r.output;
  EXPECT_EQ(count_of(r.output, "launch: flaky exited (exit code 3)"), 3u) << r.output;
  EXPECT_NE(r.output.find("restarting flaky (on-failure, restart 1 of 2)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("restarting flaky (on-failure, restart 2 of 2)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flaky failed and is not restarted (2 of 2 restarts used)"), std::string::npos) << r.output;
  // recovers: failed once, restarted, then exit 0.
  EXPECT_NE(r.output.find("launch: recovers exited (exit code 4)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("restarting recovers (on-failure, restart 1 of 3)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("launch: recovers exited (exit code 0)"), std::string::npos) << r.output;
  // once: restart never.
  EXPECT_EQ(count_of(r.output, "launch: once exited (exit code 5)"), 1u) << r.output;
  EXPECT_EQ(r.output.find("restarting once"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 component(s) failed: flaky, once"), std::string::npos) << r.output;
}

// SIGTERM to launch stops every process it started and reports how each ended.
TEST(Launch, SigtermStopsEverything) {
  const std::string dir = temp_dir("launch-sigterm");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string m = manifest(dir, "stop", "name: stop\nscenario: " + scen + "\nqos: " + source("config/qos/drivebench.xml") +
                                                  "\nhosts:\n  bench:\n    components:\n      sleeper: {command: [/bin/sleep, '120'], restart: always}\n");
  BackgroundLaunch launch({bin("drivebench"), "launch", m, "--out", dir + "/launch"}, dir + "/launch.out");
  std::smatch pid;
  std::string out;
  for (int i = 0; i < 500 && !std::regex_search(out, pid, std::regex("started sleeper \\(pid ([0-9]+)")); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    out = launch.output();
  }
  ASSERT_FALSE(pid.empty()) << out;
  const std::string sleeper = pid[1].str();
  ASSERT_TRUE(fs::exists("/proc/" + sleeper));
  kill(launch.pid, SIGTERM);
  launch.finish(30.0);
  out = launch.output();
  EXPECT_NE(out.find("stop requested"), std::string::npos) << out;
  EXPECT_NE(out.find("killed by signal"), std::string::npos) << out;   // the report names how the sleeper ended
  EXPECT_EQ(out.find("restarting sleeper"), std::string::npos) << out;  // a stop is not a failure to restart
  EXPECT_FALSE(fs::exists("/proc/" + sleeper)) << out;
}

// `drivebench run` SIGKILLed (as a test harness does when a run overstays):
// its components get SIGTERM from the kernel (PR_SET_PDEATHSIG, set up by
// dds::install_stop_handlers from DRIVEBENCH_PARENT_PID) and stop, instead of
// running on as orphans on their domain. Domain 83.
TEST(Run, ComponentsStopWhenRunIsKilled) {
  const std::string dir = temp_dir("run-killed");
  const std::string scen = short_scenario(dir, "60.0");  // far longer than the test
  Background run({bin("drivebench"), "run", "--scenario", scen, "--out", dir + "/run.h5", "--domain", "83", "--report-only"}, dir + "/run.out");
  const StepWatch watch(dir, "83");
  ASSERT_TRUE(watch.wait_for_step(100)) << read_file(dir + "/run.out");
  // The components: every process whose command line names this scenario.
  std::vector<std::string> components;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos || pid == std::to_string(run.pid)) continue;
    std::string cmd = read_file(e.path().string() + "/cmdline");
    if (cmd.find(scen) != std::string::npos) components.push_back(pid);
  }
  EXPECT_EQ(components.size(), 5u) << read_file(dir + "/run.out");
  kill(run.pid, SIGKILL);
  EXPECT_EQ(run.wait(10), -1);
  for (const auto& pid : components) {
    bool gone = false;
    for (int i = 0; i < 300 && !gone; ++i) {
      // A zombie is gone too: its parent died, init reaps it.
      const std::string stat = read_file("/proc/" + pid + "/stat");
      gone = stat.empty() || stat.find(") Z ") != std::string::npos;
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(gone) << "component pid " << pid << " still runs after its run was killed";
  }
}

// Bad manifests are refused before anything starts: exit 2 and one line naming
// the manifest file and the key.
TEST(Launch, BadManifestsAreRefusedWithClearErrors) {
  const std::string dir = temp_dir("launch-bad");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string qos = "qos: " + source("config/qos/drivebench.xml") + "\n";
  const std::string head = "name: bad\nscenario: " + scen + "\n" + qos;
  const std::string two = "hosts:\n  a: {address: 10.0.0.1, components: [plant]}\n  b: {address: 10.0.0.2, components: [controller]}\n";
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {head + "hosts:\n  bench:\n    components: [plant, contoller]\n", "hosts.bench.components.contoller: not a drivebench component"},
      {head + "transport: shm\n" + two, "transport: shm does not cross hosts"},
      {head + "transport: carrier-pigeon\n" + two, "transport: 'carrier-pigeon' is not one of: shm, udpv4, auto"},
      {head + "discovery: {kind: server, host: c, address: 10.0.0.1}\n" + two, "discovery.host: 'c' is not one of the manifest's hosts"},
      {head + "hosts:\n  bench:\n    components: {plant: {restart: sometimes}}\n", "hosts.bench.components.plant.restart: 'sometimes' is not one of: never, on-failure, always"},
      {head + "hosts:\n  bench:\n    components: {plant: {max_restarts: many}}\n", "hosts.bench.components.plant.max_restarts"},
      {head + "hosts:\n  a: {address: 10.0.0.1, components: [plant]}\n  b: {address: 10.0.0.2, components: [plant]}\n",
       "hosts.b.components.plant: already placed on host 'a'"},
      {head + "hosts:\n  a: {address: 10.0.0.300, components: [plant]}\n", "hosts.a.address: must be an IPv4 address"},
      {head + "domian: 3\nhosts:\n  bench: {components: [plant]}\n", "domian: unknown key"},
      {head + "hosts:\n  bench: {components: {bridge: {command: [relative/bridge]}}}\n", "hosts.bench.components.bridge.command: the program must be an absolute path"},
      {"name: bad\nscenario: " + dir + "/missing.yaml\n" + qos + "hosts:\n  bench: {components: [plant]}\n", "missing.yaml"},
      {"name: bad\n" + qos + "hosts:\n  bench: {components: [plant]}\n", "scenario"},
      {"name: bad\nscenario: " + scen + "\nqos: /nowhere/profiles.xml\nhosts:\n  bench: {components: [plant]}\n",
       "qos: /nowhere/profiles.xml: no such profiles file"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].expected);
    const std::string m = manifest(dir, "bad" + std::to_string(i), cases[i].text);
    const auto r = run_process({bin("drivebench"), "launch", m, "--host", "a", "--out", dir + "/out" + std::to_string(i)});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(m), std::string::npos) << r.output;  // names the file
    EXPECT_NE(r.output.find(cases[i].expected), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out" + std::to_string(i))) << "nothing may start";
  }
  // A host the manifest does not have, and a several-host manifest without --host.
  const std::string m = manifest(dir, "two", head + "transport: udpv4\n" + two);
  auto r = run_process({bin("drivebench"), "launch", m, "--host", "c"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no host named 'c' (hosts: a, b)"), std::string::npos) << r.output;
  r = run_process({bin("drivebench"), "launch", m});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("several hosts (a, b); say which with --host"), std::string::npos) << r.output;
}

// deploy systemd for host a of the shipped two-host manifest: one unit per
// process (discovery server, loadgen, plant) with the arguments, environment
// and restart policy launch would use, and a target; systemd-analyze verify
// accepts them where it exists.
TEST(Deploy, SystemdUnitsOfABenchHost) {
  const std::string dir = temp_dir("deploy-systemd");
  const auto r = run_process({bin("drivebench"), "deploy", "systemd", source("deploy/two-hosts.yaml"), "--host", "a", "--out", dir});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string server = read_file(dir + "/drivebench-two-hosts-a-discovery-server.service");
  const std::string plant = read_file(dir + "/drivebench-two-hosts-a-plant.service");
  const std::string loadgen = read_file(dir + "/drivebench-two-hosts-a-loadgen.service");
  ASSERT_TRUE(fs::exists(dir + "/drivebench-two-hosts-a.target"));
  EXPECT_FALSE(fs::exists(dir + "/drivebench-two-hosts-a-controller.service"));  // host b's
  EXPECT_NE(server.find("\nExecStart=/usr/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811\n"), std::string::npos) << server;
  EXPECT_NE(server.find("\nRestart=on-failure\n"), std::string::npos) << server;
  const std::string scenario = fs::path(source("config/scenarios/vf-speed-steps.yaml")).lexically_normal().string();
  EXPECT_NE(plant.find("\nExecStart=" + bin("drivebench-plant") + " --config " + scenario + " --ready-timeout 30\n"), std::string::npos) << plant;
  EXPECT_NE(plant.find("\nRestart=no\n"), std::string::npos) << plant;
  EXPECT_NE(plant.find("drivebench-two-hosts-a-discovery-server.service"), std::string::npos) << "plant after the server\n" << plant;
  for (const auto* unit : {&plant, &loadgen}) {
    EXPECT_NE(unit->find("\nEnvironment=DRIVEBENCH_PEERS=loadgen,logger,estimator,controller\n"), std::string::npos) << *unit;
    EXPECT_NE(unit->find("\nEnvironment=DRIVEBENCH_DOMAIN=0\n"), std::string::npos) << *unit;
    EXPECT_NE(unit->find("\nEnvironment=DRIVEBENCH_QOS_FILE=" + dir + "/profiles.xml\n"), std::string::npos) << *unit;
    EXPECT_NE(unit->find("\nEnvironment=DRIVEBENCH_QOS_PARTICIPANT=deployment.participant\n"), std::string::npos) << *unit;
  }
  const std::string profiles = read_file(dir + "/profiles.xml");
  EXPECT_NE(profiles.find("<address>10.77.0.1</address><port>11811</port>"), std::string::npos) << profiles;

  // A restart policy maps onto Restart= and a start limit.
  const std::string scen = short_scenario(dir, "0.1");
  const std::string m = manifest(dir, "rt", "name: rt\nscenario: " + scen + "\nqos: " + source("config/qos/drivebench.xml") +
                                                "\nhosts:\n  bench:\n    components: {plant: {restart: on-failure, max_restarts: 4}, telemetry: {restart: always}}\n");
  ASSERT_EQ(run_process({bin("drivebench"), "deploy", "systemd", m, "--host", "bench", "--out", dir + "/rt"}).exit_code, 0);
  const std::string rt_plant = read_file(dir + "/rt/drivebench-rt-bench-plant.service");
  EXPECT_NE(rt_plant.find("\nRestart=on-failure\n"), std::string::npos) << rt_plant;
  EXPECT_NE(rt_plant.find("\nStartLimitBurst=5\n"), std::string::npos) << rt_plant;
  EXPECT_NE(read_file(dir + "/rt/drivebench-rt-bench-telemetry.service").find("\nRestart=always\n"), std::string::npos);

  for (const char* sa : {"/usr/bin/systemd-analyze", "/bin/systemd-analyze"}) {
    if (!fs::exists(sa)) continue;
    std::vector<std::string> argv{sa, "verify", "--man=no"};
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".service" || e.path().extension() == ".target") argv.push_back(e.path().string());
    const auto v = run_process(argv);
    // Only what it says about our units counts (a container may lack other parts of systemd).
    EXPECT_EQ(v.output.find("drivebench-two-hosts-a"), std::string::npos) << v.output;
    break;
  }
}
