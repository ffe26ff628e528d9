// DDS Security: a secured lockstep run reproduces the simulation;
// a participant without certificates sees nothing and commands nobody; a
// participant with a valid certificate but no permission to write inverter
// commands cannot create the writer; a forged permissions document is refused.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <regex>
#include <thread>

#include "process.hpp"

using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

constexpr int kSteps = 3000;  // 0.3 s at 10 kHz

std::string secured_scenario(const std::string& name, const std::string& governance) {
  const std::string path = scenario_variant(temp_dir("scenario-" + name), name, {{"duration: 6.0", "duration: 0.3"}});
  write_file(path, read_file(path) + "\nsecurity:\n  enabled: true\n  dir: " + pki() + "\n  governance: " + governance + "\n");
  return path;
}

struct Probe {
  Background process;
  Probe(const std::string& log, const std::string& domain, const std::string& identity, const std::string& dir, bool write)
      : process(args(domain, identity, dir, write), log) {}
  static std::vector<std::string> args(const std::string& domain, const std::string& identity, const std::string& dir, bool write) {
    std::vector<std::string> a{bin("drivebench-security-probe"), "--domain", domain, "--identity", identity, "--security-dir", dir,
                               "--qos", source("config/qos/drivebench.xml"), "--read"};
    if (write) a.push_back("--write");
    return a;
  }
  /// Waits until the probe has created its entities (or exited).
  void wait_ready() {
    for (int i = 0; i < 600 && process.output().find("ready") == std::string::npos; ++i) {
      if (kill(process.pid, 0) != 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  /// Stops it and returns its report line's numbers.
  std::map<std::string, long> stop() {
    kill(process.pid, SIGTERM);
    process.wait(30);
    std::map<std::string, long> n;
    std::smatch m;
    const std::string out = process.output();
    if (std::regex_search(out, m, std::regex(R"(probe: received=(\d+) reader_matched_max=(\d+) writer_matched_max=(\d+) written=(\d+))"))) {
      n["received"] = std::stol(m[1]);
      n["reader_matched"] = std::stol(m[2]);
      n["writer_matched"] = std::stol(m[3]);
      n["written"] = std::stol(m[4]);
    }
    return n;
  }
};

/// A forged identity "forged" in <dir>/forged-pki: telemetry's certificate and
/// key with the controller's signed permissions (which name another subject).
std::string forged_pki(const std::string& dir) {
  const std::string forged = dir + "/forged-pki";
  fs::create_directories(forged);
  for (const char* f : {"ca.cert.pem", "governance-loop-sign.p7s"}) fs::copy_file(pki() + "/" + f, forged + "/" + f);
  fs::copy_file(pki() + "/telemetry.cert.pem", forged + "/forged.cert.pem");
  fs::copy_file(pki() + "/telemetry.key.pem", forged + "/forged.key.pem");
  fs::copy_file(pki() + "/controller.permissions.p7s", forged + "/forged.permissions.p7s");
  return forged;
}

}  // namespace

// Domain 108 (no bench): access control acts when an entity is created. The
// telemetry identity (valid certificate) may read the measurements but gets no
// inverter-command writer; the controller identity, the control, gets one; a
// forged identity (telemetry's certificate with the controller's permissions)
// gets no participant at all. The unauthenticated outsider's commands reaching
// nobody while a secured bench runs is SecuredLaunch.BenchFromTheExampleManifestRecordsEveryRow.
TEST(Security, WriteRightsOnInverterCommandsAreCheckedPerIdentity) {
  const std::string dir = temp_dir("command-rights");
  const std::string forged = forged_pki(dir);
  for (const auto& [identity, allowed] : std::vector<std::pair<std::string, bool>>{{"telemetry", false}, {"controller", true}}) {
    Background probe({bin("drivebench-security-probe"), "--domain", "108", "--identity", identity, "--security-dir", pki(), "--governance",
                      "loop-sign", "--qos", source("config/qos/drivebench.xml"), "--read", "--write"},
                     dir + "/" + identity + ".log");
    for (int i = 0; i < 600 && probe.output().find("ready") == std::string::npos && kill(probe.pid, 0) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(probe.pid, SIGTERM);
    EXPECT_EQ(probe.wait(30), 0) << identity << "\n" << probe.output();
    EXPECT_NE(probe.output().find("reader measurements: created"), std::string::npos) << identity << "\n" << probe.output();
    const std::string want = allowed ? "writer inverter_command: created" : "writer inverter_command: refused";
    EXPECT_NE(probe.output().find(want), std::string::npos) << identity << "\n" << probe.output();
  }
  Background impostor({bin("drivebench-security-probe"), "--domain", "108", "--identity", "forged", "--security-dir", forged, "--governance",
                       "loop-sign", "--qos", source("config/qos/drivebench.xml"), "--read", "--write"},
                      dir + "/impostor.log");
  EXPECT_NE(impostor.wait(60), 0) << impostor.output();
  EXPECT_NE(impostor.output().find("participant: refused"), std::string::npos) << impostor.output();
  EXPECT_EQ(impostor.output().find("writer inverter_command: created"), std::string::npos) << impostor.output();
}

// The secured five-process lockstep run equals the simulation bit for bit while
// an unauthenticated participant reads the measurements and floods inverter
// commands (enable, full duty on phase a) for every step; it receives nothing and
// matches nobody. A telemetry identity (valid certificate, may read measurements,
// may not write inverter commands) receives the loop but its writer is refused.
TEST(Security, SecuredRunEqualsSimAndOutsidersCannotCommandTheMotor) {
  const std::string scenario = secured_scenario("secured", "loop-sign");
  const std::string dir = temp_dir("secured");
  const std::string forged = forged_pki(dir);

  Probe outsider(dir + "/outsider.log", "105", "none", pki(), true);
  Probe telemetry(dir + "/telemetry.log", "105", "telemetry", pki(), true);
  Probe impostor(dir + "/impostor.log", "105", "forged", forged, true);
  outsider.wait_ready();
  telemetry.wait_ready();
  EXPECT_NE(impostor.process.wait(60), 0) << impostor.process.output();
  EXPECT_NE(impostor.process.output().find("participant: refused"), std::string::npos) << impostor.process.output();
  ASSERT_NE(outsider.process.output().find("writer inverter_command: created"), std::string::npos) << outsider.process.output();
  ASSERT_NE(telemetry.process.output().find("reader measurements: created"), std::string::npos) << telemetry.process.output();
  EXPECT_NE(telemetry.process.output().find("writer inverter_command: refused"), std::string::npos) << telemetry.process.output();

  // Secured discovery authenticates every pair of participants (five components and
  // two probes here): give it the time docs/security.md asks for on a loaded host
  // (in one clean-clone run the plant matched nobody within run's default 20 s).
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "105", "--report-only",
                                "--timeout", "300"},
                               {"DRIVEBENCH_READY_TIMEOUT=120"});
  const auto out_n = outsider.stop();
  const auto tel_n = telemetry.stop();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", dir + "/sim.h5"});
  // Exit 6: the criteria cannot be judged in 0.3 s (sim has no --report-only); the file is complete.
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;
  // Had one flooded command reached the plant, the trajectory would leave the sim's.
  expect_identical_loop_tables(dir + "/run.h5", dir + "/sim.h5", kSteps);

  ASSERT_FALSE(out_n.empty()) << outsider.process.output();
  EXPECT_GT(out_n.at("written"), 0) << outsider.process.output();
  EXPECT_EQ(out_n.at("received"), 0) << outsider.process.output();
  EXPECT_EQ(out_n.at("reader_matched"), 0) << outsider.process.output();
  EXPECT_EQ(out_n.at("writer_matched"), 0) << outsider.process.output();
  // The authorised reader saw the loop: the outsider's zero is not a probe that
  // hears nothing. (In 2 of about 8 runs on 2026-12-15 this probe never matched
  // the plant that joined after it; that is why the test is out of the suite,
  // docs/security.md, "Limits".)
  ASSERT_FALSE(tel_n.empty()) << telemetry.process.output();
  EXPECT_GT(tel_n.at("received"), 0) << telemetry.process.output();
  EXPECT_EQ(tel_n.at("written"), 0) << telemetry.process.output();
}

// Domain 107 (no bench): only the scenario player (loadgen) may publish the
// speed reference. Operator tools and the webmon set it through parameter
// requests to the player, so their identities get no write right on
// it; the loadgen identity is the control that the probe's writer can be made.
TEST(Security, OnlyTheScenarioPlayerMayWriteTheReference) {
  const std::string dir = temp_dir("reference-rights");
  for (const auto& [identity, allowed] : std::vector<std::pair<std::string, bool>>{{"operator", false}, {"webmon", false}, {"loadgen", true}}) {
    Background probe({bin("drivebench-security-probe"), "--domain", "107", "--identity", identity, "--security-dir", pki(), "--governance",
                      "loop-sign", "--qos", source("config/qos/drivebench.xml"), "--try-reference"},
                     dir + "/" + identity + ".log");
    for (int i = 0; i < 600 && probe.output().find("ready") == std::string::npos && kill(probe.pid, 0) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(probe.pid, SIGTERM);
    EXPECT_EQ(probe.wait(30), 0) << identity << "\n" << probe.output();
    const std::string want = allowed ? "writer reference: created" : "writer reference: refused";
    EXPECT_NE(probe.output().find(want), std::string::npos) << identity << "\n" << probe.output();
  }
}

// The probe's control experiment: without security the same unauthenticated
// probe does receive the measurements of the drive.
TEST(Security, WithoutSecurityTheOutsiderProbeHearsTheLoop) {
  const std::string dir = temp_dir("open");
  const std::string scenario = scenario_variant(dir, "open", {{"duration: 6.0", "duration: 0.3"}});
  Probe outsider(dir + "/outsider.log", "106", "none", "", false);
  outsider.wait_ready();
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "106", "--report-only"});
  const auto n = outsider.stop();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_FALSE(n.empty()) << outsider.process.output();
  EXPECT_GT(n.at("received"), 0) << outsider.process.output();
  EXPECT_GT(n.at("reader_matched"), 0) << outsider.process.output();
}

// Bad security configuration: one line naming the key or the missing file, exit 2.
TEST(Security, MissingFilesAreNamed) {
  const std::string dir = temp_dir("badsec");
  const std::string base = scenario_variant(dir, "base", {{"duration: 6.0", "duration: 0.3"}});
  write_file(dir + "/nodir.yaml", read_file(base) + "\nsecurity:\n  enabled: true\n  dir: " + dir + "/no-such-pki\n");
  auto r = run_process({bin("drivebench-plant"), "--config", dir + "/nodir.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("security.dir"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no-such-pki"), std::string::npos) << r.output;

  write_file(dir + "/badgov.yaml", read_file(base) + "\nsecurity:\n  dir: " + pki() + "\n  governance: sign-everything\n");
  r = run_process({bin("drivebench-plant"), "--config", dir + "/badgov.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("governance-sign-everything.p7s"), std::string::npos) << r.output;

  // A component whose certificate is missing from the directory.
  const std::string partial = dir + "/partial-pki";
  fs::create_directories(partial);
  for (const char* f : {"ca.cert.pem", "governance-loop-open.p7s"}) fs::copy_file(pki() + "/" + f, partial + "/" + f);
  r = run_process({bin("drivebench-plant"), "--config", base}, {"DRIVEBENCH_SECURITY_DIR=" + partial, "DRIVEBENCH_DOMAIN=107"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(partial + "/plant.cert.pem: missing"), std::string::npos) << r.output;
}
