// DDS Security from a deployment manifest: `drivebench launch` of
// deploy/secured-bench.yaml gives each component its own identity and records
// every step; `deploy systemd` writes the same environment into the units; bad
// `security:` / `identity:` keys are refused naming the manifest and the key.
// And `drivebench run` out of wall-clock time is an error, not a short file
// (the cause of the 61-88 % rows of secured bench loops, docs/security.md).
// DDS domains 120-122 (reserved for these tests).
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  if (p == std::string::npos) throw std::runtime_error("'" + from + "' not in the text");
  return text.replace(p, from.size(), to);
}

/// deploy/secured-bench.yaml with the PKI, domain and scenario of a test, written into `dir`.
std::string secured_manifest(const std::string& dir, const std::string& domain, const std::string& scenario, const std::string& security_dir) {
  std::string m = read_file(source("deploy/secured-bench.yaml"));
  m = replaced(m, "dir: ../pki ", "dir: " + security_dir + " ");
  m = replaced(m, "domain: 0\n", "domain: " + domain + "\nqos: " + source("config/qos/drivebench.xml") + "\n");
  m = replaced(m, "scenario: ../config/scenarios/vf-speed-steps.yaml", "scenario: " + scenario);
  // Secured discovery took over 60 s once while the 2-core VM ran at load average 35-40.
  m = replaced(m, "ready_timeout: 60 ", "ready_timeout: 180 ");
  const std::string path = dir + "/secured-bench.yaml";
  write_file(path, m);
  return path;
}

}  // namespace

// The shipped secured manifest (PKI made by make-pki.sh, loop-open): launch
// completes, every component exits 0, and the logger's file holds every step of
// every loop table, bit for bit the simulation's, with a zero-gap report. An
// unauthenticated participant on the same domain hears nothing, and the inverter
// commands it floods match no reader (security was on).
TEST(SecuredLaunch, BenchFromTheExampleManifestRecordsEveryRow) {
  const std::string dir = temp_dir("secured-launch");
  const std::string scen = short_scenario(dir, "0.3");
  const std::string m = secured_manifest(dir, "120", scen, pki());
  // The outsider also floods inverter commands (enable, full duty on phase a) the whole time.
  Background outsider({bin("drivebench-security-probe"), "--domain", "120", "--identity", "none", "--security-dir", pki(), "--qos",
                       source("config/qos/drivebench.xml"), "--read", "--write"},
                      dir + "/outsider.log");
  for (int i = 0; i < 600 && outsider.output().find("ready") == std::string::npos && kill(outsider.pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/launch"});
  kill(outsider.pid, SIGTERM);
  outsider.wait(30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DDS Security on (governance loop-open, " + pki() + ")"), std::string::npos) << r.output;
  for (const char* c : {"plant", "estimator", "controller", "loadgen", "logger"})
    EXPECT_NE(r.output.find(std::string("launch: ") + c + " exited (exit code 0)"), std::string::npos) << c << "\n" << r.output;

  // The logger's own completeness report: 3000 received and 0 gaps on each loop topic.
  const std::string report = read_file(dir + "/launch/logger.log");
  for (const char* t : {"measurements", "plant_truth", "estimate", "inverter_command", "load_command", "reference"}) {
    std::smatch row;
    ASSERT_TRUE(std::regex_search(report, row, std::regex(std::string("\\n  ") + t + R"( +(\d+) +(\d+) +(\d+) +(\d+) +\d+ +(\d+))"))) << t << "\n" << report;
    EXPECT_EQ(row[1].str(), "3000") << t << " received\n" << report;
    EXPECT_EQ(row[2].str(), "3000") << t << " expected\n" << report;
    EXPECT_EQ(row[3].str(), "0") << t << " gaps\n" << report;
    EXPECT_EQ(row[4].str(), "3000") << t << " recorded\n" << report;
    EXPECT_EQ(row[5].str(), "0") << t << " drops\n" << report;
  }
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;
  expect_identical_loop_tables(dir + "/launch/run.h5", dir + "/sim.h5", 3000);

  std::smatch n;
  const std::string probe = outsider.output();
  ASSERT_TRUE(std::regex_search(probe, n, std::regex(R"(probe: received=(\d+) reader_matched_max=(\d+) writer_matched_max=(\d+) written=(\d+))"))) << probe;
  EXPECT_EQ(n[1].str(), "0") << probe;
  EXPECT_EQ(n[2].str(), "0") << probe;
  // Its commands reached nobody: no reader matched its writer (and the file is the sim's, above).
  EXPECT_EQ(n[3].str(), "0") << probe;
  EXPECT_GT(std::stol(n[4].str()), 0) << probe;
}

// deploy systemd of the secured manifest: every unit carries the directory and
// governance, and each its own identity; a bridge with `identity: plant`
// authenticates as the plant, a process with `identity: none` gets none.
TEST(SecuredLaunch, SystemdUnitsCarryEachComponentsIdentity) {
  const std::string dir = temp_dir("secured-systemd");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string m = secured_manifest(dir, "121", scen, pki());
  const auto r = run_process({bin("drivebench"), "deploy", "systemd", m, "--host", "bench", "--out", dir + "/units"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* c : {"plant", "estimator", "controller", "loadgen", "logger"}) {
    SCOPED_TRACE(c);
    const std::string unit = read_file(dir + "/units/drivebench-secured-bench-bench-" + c + ".service");
    EXPECT_NE(unit.find("\nEnvironment=DRIVEBENCH_SECURITY_DIR=" + pki() + "\n"), std::string::npos) << unit;
    EXPECT_NE(unit.find("\nEnvironment=DRIVEBENCH_SECURITY_GOVERNANCE=loop-open\n"), std::string::npos) << unit;
    EXPECT_NE(unit.find(std::string("\nEnvironment=DRIVEBENCH_IDENTITY=") + c + "\n"), std::string::npos) << unit;
    EXPECT_EQ(unit.find("DRIVEBENCH_IDENTITY=", unit.find("DRIVEBENCH_IDENTITY=") + 1), std::string::npos) << "one identity\n" << unit;
  }

  const std::string bridged = dir + "/bridged.yaml";
  write_file(bridged, "name: bridged\nscenario: " + scen + "\nqos: " + source("config/qos/drivebench.xml") + "\nsecurity:\n  dir: " + pki() +
                          "\n  governance: encrypt-all\nhosts:\n  bench:\n    components:\n"
                          "      controller:\n      bridge: {command: [/bin/true], identity: plant}\n      clock: {command: [/bin/true], identity: none}\n");
  ASSERT_EQ(run_process({bin("drivebench"), "deploy", "systemd", bridged, "--host", "bench", "--out", dir + "/bridged"}).exit_code, 0);
  const std::string bridge = read_file(dir + "/bridged/drivebench-bridged-bench-bridge.service");
  EXPECT_NE(bridge.find("\nEnvironment=DRIVEBENCH_IDENTITY=plant\n"), std::string::npos) << bridge;
  EXPECT_NE(bridge.find("\nEnvironment=DRIVEBENCH_SECURITY_GOVERNANCE=encrypt-all\n"), std::string::npos) << bridge;
  const std::string clock = read_file(dir + "/bridged/drivebench-bridged-bench-clock.service");
  EXPECT_EQ(clock.find("DRIVEBENCH_IDENTITY"), std::string::npos) << clock;

  // security: false is the deployment's word over a scenario that turns it on.
  const std::string off = dir + "/off.yaml";
  write_file(off, "name: off\nscenario: " + scen + "\nqos: " + source("config/qos/drivebench.xml") +
                      "\nsecurity: false\nhosts:\n  bench:\n    components: [plant]\n");
  ASSERT_EQ(run_process({bin("drivebench"), "deploy", "systemd", off, "--host", "bench", "--out", dir + "/off"}).exit_code, 0);
  const std::string plant = read_file(dir + "/off/drivebench-off-bench-plant.service");
  EXPECT_NE(plant.find("\nEnvironment=DRIVEBENCH_SECURITY_DIR=off\n"), std::string::npos) << plant;
  EXPECT_EQ(plant.find("DRIVEBENCH_IDENTITY"), std::string::npos) << plant;
}

// Bad security input is refused before anything starts: exit 2, one line naming
// the manifest (or the scenario) and the key, and what is missing.
TEST(SecuredLaunch, BadSecurityKeysAreRefusedWithClearErrors) {
  const std::string dir = temp_dir("secured-bad");
  const std::string scen = short_scenario(dir, "0.1");
  const std::string qos = "qos: " + source("config/qos/drivebench.xml") + "\n";
  const std::string head = "name: bad\nscenario: " + scen + "\n" + qos;
  const std::string bench = "hosts:\n  bench:\n    components: [plant, logger]\n";
  // A PKI without the logger's certificate.
  const std::string partial = dir + "/partial-pki";
  fs::create_directories(partial);
  for (const auto& e : fs::directory_iterator(pki()))
    if (e.path().filename().string().rfind("logger.", 0) != 0) fs::copy_file(e.path(), partial + "/" + e.path().filename().string());
  const std::string sec = "security: {dir: " + pki() + "}\n";
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {head + "security: true\n" + bench, "security: must be false or a mapping {dir: DIR, governance"},
      {head + "security: {governance: loop-open}\n" + bench, "security.dir: required when security is enabled"},
      {head + "security: {dir: " + dir + "/no-such-pki}\n" + bench, "security.dir: '" + dir + "/no-such-pki' is not a directory"},
      {head + "security: {dir: " + pki() + ", governance: sign-everything}\n" + bench,
       "security.dir: " + pki() + "/governance-sign-everything.p7s: missing governance document"},
      {head + "security: {dir: " + pki() + ", governence: loop-sign}\n" + bench, "security.governence: unknown key"},
      {head + "security: {dir: " + partial + "}\n" + bench,
       "hosts.bench.components.logger: identity 'logger': " + partial + "/logger.cert.pem: missing"},
      {head + sec + "hosts:\n  bench:\n    components: {bridge: {command: [/bin/true]}}\n",
       "hosts.bench.components.bridge: identity 'bridge': " + pki() + "/bridge.cert.pem: missing"},
      {head + sec + "hosts:\n  bench:\n    components: {plant: {identity: controller}}\n",
       "hosts.bench.components.plant.identity: only a component with a `command` names its identity"},
      {head + sec + "hosts:\n  bench:\n    components: {bridge: {command: [/bin/true], identity: ../plant}}\n",
       "hosts.bench.components.bridge.identity: must be a plain identity name"},
      {head + sec + "transport: udpv4\ndiscovery: {kind: server, host: bench, address: 127.0.0.1}\n" + bench,
       "security: DDS Security with `discovery: {kind: server}` is not supported (Fast DDS 2.9.1"},
      {head + sec + "environment: {DRIVEBENCH_IDENTITY: operator}\n" + bench, "environment.DRIVEBENCH_IDENTITY: set by launch from the manifest"},
      {head + sec + "transport: shm\n" + bench, "transport: shm is refused with security: Fast DDS 2.9 creates its shared-memory segments"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].expected);
    const std::string m = dir + "/bad" + std::to_string(i) + ".yaml";
    write_file(m, cases[i].text);
    const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/out" + std::to_string(i)});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(m + ": "), std::string::npos) << r.output;  // names the file
    EXPECT_NE(r.output.find(cases[i].expected), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out" + std::to_string(i))) << "nothing may start";
    const auto d = run_process({bin("drivebench"), "deploy", "systemd", m, "--host", "bench", "--out", dir + "/units" + std::to_string(i)});
    EXPECT_EQ(d.exit_code, 2) << d.output;
    EXPECT_NE(d.output.find(cases[i].expected), std::string::npos) << d.output;
  }
  // No `security:` in the manifest: the scenario's is checked the same way, and named.
  const std::string secured_scen = dir + "/secured-scenario.yaml";
  write_file(secured_scen, read_file(scen) + "\nsecurity:\n  dir: " + partial + "\n");
  const std::string m = dir + "/from-scenario.yaml";
  write_file(m, "name: bad\nscenario: " + secured_scen + "\n" + qos + bench);
  const auto r = run_process({bin("drivebench"), "launch", m, "--out", dir + "/out-scenario"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(m + ": hosts.bench.components.logger: identity 'logger': " + partial + "/logger.cert.pem: missing"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(secured_scen + ": security (no `security:` in " + m + ")"), std::string::npos) << r.output;
}

// `drivebench run` out of wall-clock time with the plant still running fails
// and says so. Before, it stopped the components (each exits 0 when stopped,
// the logger closes a valid partial file) and reported success: a secured bench
// loop at 142 steps/s stopped after 240 s + 20 s grace "completed" with 36 535
// of its 60 000 rows. 60 simulated s cannot finish in 3 s (the fastest loop
// here does about 1 000 steps/s; 600 000 are needed).
TEST(SecuredLaunch, RunOutOfWallClockTimeIsAFailureNotAShortFile) {
  const std::string dir = temp_dir("run-budget");
  const std::string scen = short_scenario(dir, "60.0");
  const auto r = run_process({bin("drivebench"), "run", "--scenario", scen, "--out", dir + "/run.h5", "--domain", "122", "--timeout", "3",
                              "--report-only"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("run: the wall-clock budget of 3 s passed before the plant finished"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(dir + "/run.h5 holds only part of the run"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("recorded:"), std::string::npos) << "no summary of a partial run\n" << r.output;
}
