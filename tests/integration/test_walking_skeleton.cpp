// Acceptance of the walking skeleton, against the real processes.
#include <gtest/gtest.h>

#include <algorithm>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>
#include <cstring>
#include <filesystem>
#include <regex>

#include "drivebench/config/config.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

const std::string kScenario = source("config/scenarios/vf-speed-steps.yaml");
const std::vector<std::string> kLoopTables = {"measurements", "plant_truth", "estimate", "inverter_command", "load_command", "reference"};

/// The default scenario with some lines replaced, in a fresh temporary directory.
std::string variant(const std::string& name, std::vector<std::pair<std::string, std::string>> edits, const std::string& extra = "") {
  const std::string path = scenario_variant(temp_dir("scenario-" + name), name, std::move(edits));
  if (!extra.empty()) write_file(path, read_file(path) + extra);
  return path;
}

struct TempScenario {
  std::string path;
  ~TempScenario() { std::remove(path.c_str()); }
};

}  // namespace

// One lockstep run of the default scenario over DDS and one in-process sim:
// every field of every loop topic identical step by step, no seq missing,
// and the speed steps tracked within 2 % (truth from plant_truth).
TEST(WalkingSkeleton, LockstepRunEqualsSimAndTracksTheSpeedSteps) {
  // The default scenario's three steps, 1.5 s apart instead of 2 s: 40 000
  // lockstep steps instead of 60 000 keep the suite's time in budget.
  TempScenario s{variant("steps", {{"duration: 6.0", "duration: 4.0"},
                                   {"points: [[0, 1200], [2, 1400], [4, 1000]]", "points: [[0, 1200], [1.5, 1400], [3, 1000]]"}})};
  const std::string dir = temp_dir("lockstep");
  const auto run = run_process({bin("drivebench"), "run", "--scenario", s.path, "--out", dir + "/run.h5", "--domain", "41"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", s.path, "--out", dir + "/sim.h5"});
  ASSERT_EQ(sim.exit_code, 0) << sim.output;

  expect_identical_loop_tables(dir + "/run.h5", dir + "/sim.h5", 40000);
  if (HasFatalFailure()) return;
  record::H5Reader a(dir + "/run.h5");
  // Speed tracking in steady state: last 0.5 s of each reference step.
  const auto time = a.read_f64("drive0/plant_truth", "sim_time");
  const auto speed = a.read_f64("drive0/plant_truth", "omega_m");
  const std::vector<std::tuple<double, double, double>> windows = {{1.0, 1.5, 1200}, {2.5, 3.0, 1400}, {3.5, 4.0, 1000}};
  for (const auto& [t0, t1, rpm] : windows) {
    const double ref = rpm * 2.0 * M_PI / 60.0;
    int n = 0;
    for (std::size_t k = 0; k < time.size(); ++k) {
      if (time[k] < t0 || time[k] >= t1) continue;
      ASSERT_LT(std::abs(speed[k] - ref) / ref, 0.02) << "t = " << time[k] << " s, speed " << speed[k] * 60 / (2 * M_PI) << " rpm vs " << rpm;
      ++n;
    }
    EXPECT_GT(n, 4000);
  }
  // The scenario report's distance is the integral of the true wheel speed (R 0.23 m, gear 2).
  std::smatch dm;
  ASSERT_TRUE(std::regex_search(sim.output, dm, std::regex(R"(distance ([0-9.]+) km)"))) << sim.output;
  double distance = 0.0;
  for (double wk : speed) distance += wk * 1e-4 * 0.23 / 2.0;
  EXPECT_NEAR(std::stod(dm[1]), distance / 1000.0, 0.0011) << sim.output;
  // The logger's completeness report: received equals expected for each topic, no gaps.
  const std::string report = read_file(dir + "/logger.log");
  for (const auto& t : kLoopTables) {
    const std::regex row(t + R"(\s+40000\s+40000\s+0\s+40000\s+1\s+0)");  // received expected gaps recorded every drops
    EXPECT_TRUE(std::regex_search(report, row)) << report;
  }
}

TEST(WalkingSkeleton, RealtimeModeRunsAndReportsLateCommands) {
  // No command timeout: the late commands of a loaded machine are what this test counts, not a trip.
  TempScenario s{variant("rt", {{"duration: 6.0", "duration: 2.0"}, {"max_speed_rpm: 3000}", "max_speed_rpm: 3000, command_timeout_steps: 0}"}})};
  const std::string dir = temp_dir("realtime");
  const auto run = run_process({bin("drivebench"), "run", "--scenario", s.path, "--mode", "realtime", "--out", dir + "/run.h5", "--domain",
                                "42", "--report-only"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run.output, m, std::regex(R"(late commands: (\d+) of (\d+) plant periods)"))) << run.output;
  const auto late = std::stoull(m[1]);
  EXPECT_EQ(std::stoull(m[2]), 20000u) << "the plant ran every period of the 2 s at 10 kHz";
  EXPECT_LE(late, 20000u);  // a count of the 20 000 periods, whatever the machine's load
  record::H5Reader r(dir + "/run.h5");
  // Paced by the clock: the run took at least its simulated time.
  const auto stamps = r.read_i64("drive0/measurements", "publish_time_ns");
  ASSERT_GT(stamps.size(), 100u);
  EXPECT_GE(static_cast<double>(stamps.back() - stamps.front()) * 1e-9, 1.9 * static_cast<double>(stamps.size()) / 20000.0);
  // Overruns: periods the plant began after their deadline. A measurement
  // recorded more than 1 ms behind the schedule of the first one means the
  // next period's deadline had passed before the plant slept: it must show.
  ASSERT_TRUE(std::regex_search(run.output, m, std::regex(R"(plant overruns: (\d+) of (\d+) periods began after their deadline \([0-9.]+ %\), at most ([0-9.]+) ms behind)")))
      << run.output;
  const auto overruns = std::stoull(m[1]);
  EXPECT_LE(overruns, std::stoull(m[2]));
  const auto seq = r.read_u64("drive0/measurements", "seq");
  double max_lag_ms = 0;
  for (std::size_t i = 0; i + 1 < seq.size(); ++i)
    max_lag_ms = std::max(max_lag_ms, (static_cast<double>(stamps[i] - stamps[0]) - static_cast<double>(seq[i] - seq[0]) * 1e5) * 1e-6);
  if (max_lag_ms > 1.0) {
    EXPECT_GT(overruns, 0u) << "recorded up to " << max_lag_ms << " ms behind\n" << run.output;
    EXPECT_GT(std::stod(m[3]), 0.0) << run.output;
  }
  std::printf("real time, five processes: %llu overruns, recorded up to %.1f ms behind the schedule\n", static_cast<unsigned long long>(overruns), max_lag_ms);
}

// Bad configuration: each process exits non-zero with one message naming the key.
struct BadConfigCase {
  std::string name;
  std::vector<std::pair<std::string, std::string>> edits;
  std::string expect_in_message;
  bool bad_motor = false;
};

class BadConfig : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

static const std::vector<BadConfigCase>& bad_cases() {
  static const std::vector<BadConfigCase> cases = {
      {"unknown_key", {{"  substeps: 4", "  substeps: 4\n  substepz: 4"}}, "plant.substepz"},
      {"wrong_type", {{"  substeps: 4", "  substeps: four"}}, "plant.substeps"},
      {"negative_resistance", {}, "motor.Rs", true},
  };
  return cases;
}

TEST_P(BadConfig, ProcessRefusesWithTheKey) {
  const auto& [process, index] = GetParam();
  const auto& c = bad_cases()[static_cast<std::size_t>(index)];
  std::string motor_path;
  TempScenario s;
  if (c.bad_motor) {
    motor_path = temp_dir("motor") + "/negative-rs.yaml";
    std::string motor = read_file(source("config/motors/thesis-classic.yaml"));
    motor.replace(motor.find("Rs: 12.5"), 8, "Rs: -12.5");
    write_file(motor_path, motor);
    s.path = variant(c.name, {{"motor: ../motors/thesis-classic.yaml", "motor: " + motor_path}});
  } else {
    s.path = variant(c.name, c.edits);
  }
  const std::vector<std::string> argv = process == "drivebench" ? std::vector<std::string>{bin("drivebench"), "sim", "--scenario", s.path}
                                                                : std::vector<std::string>{bin(process), "--config", s.path};
  const auto r = run_process(argv);
  if (!motor_path.empty()) std::remove(motor_path.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(c.expect_in_message), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".yaml"), std::string::npos) << "the message names the file: " << r.output;
}

INSTANTIATE_TEST_SUITE_P(EveryProcess, BadConfig,
                         ::testing::Combine(::testing::Values("drivebench-plant", "drivebench-estimator", "drivebench-controller",
                                                              "drivebench-loadgen", "drivebench-logger", "drivebench"),
                                            ::testing::Values(0, 1, 2)),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param) + "_" + bad_cases()[static_cast<std::size_t>(std::get<1>(info.param))].name;
                           for (auto& ch : n) if (ch == '-') ch = '_';
                           return n;
                         });

TEST(WalkingSkeleton, MissingConfigFileIsNamed) {
  const auto r = run_process({bin("drivebench-plant"), "--config", "/nonexistent/scenario.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/scenario.yaml"), std::string::npos) << r.output;
}

TEST(WalkingSkeleton, EveryProcessHasHelp) {
  for (const char* p : {"drivebench-plant", "drivebench-estimator", "drivebench-controller", "drivebench-loadgen", "drivebench-logger", "drivebench"}) {
    const auto r = run_process({bin(p), "--help"});
    EXPECT_EQ(r.exit_code, 0) << p << ": " << r.output;
    EXPECT_NE(r.output.find("--"), std::string::npos) << p;
  }
}

TEST(WalkingSkeleton, FailedChildIsReportedWithNameAndExitCode) {
  // A deployment without a controller: the plant times out waiting for commands.
  const auto r = run_process({bin("drivebench"), "run", "--scenario", kScenario, "--out", temp_dir("nochild") + "/run.h5", "--domain", "43",
                              "--components", "plant,loadgen,logger", "--timeout", "60"},
                             {"DRIVEBENCH_READY_TIMEOUT=3", "DRIVEBENCH_PEER_TIMEOUT=5"});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("component plant failed (exit code"), std::string::npos) << r.output;
}

// SIGTERM to the logger in the middle of a run: it drains, closes the file and
// exits 0; everything it recorded is readable with ordinary (non-SWMR) tools.
TEST(WalkingSkeleton, LoggerClosesItsFileOnSigterm) {
  TempScenario s{variant("sigterm", {{"duration: 6.0", "duration: 30.0"}})};
  const std::string dir = temp_dir("sigterm");
  const std::string file = dir + "/run.h5";
  const std::string env = "DRIVEBENCH_PEERS=estimator,controller,loadgen,logger DRIVEBENCH_DOMAIN=44 ";
  // The whole bench in real time, in the background; the test stops it.
  const std::string cmd = env + "sh -c '" + bin("drivebench-logger") + " --config " + s.path + " --mode realtime --out " + file + " > " + dir +
                          "/logger.log 2>&1 & echo $! > " + dir + "/logger.pid; for c in estimator controller loadgen plant; do " +
                          bin("drivebench-") + "$c --config " + s.path + " --mode realtime > " + dir + "/$c.log 2>&1 & echo $! >> " + dir +
                          "/others.pid; done'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const pid_t logger = std::stoi(read_file(dir + "/logger.pid"));
  std::this_thread::sleep_for(std::chrono::seconds(8));
  ASSERT_EQ(kill(logger, SIGTERM), 0);
  int waited = 0;
  while (kill(logger, 0) == 0 && waited++ < 200) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const bool logger_gone = kill(logger, 0) != 0;
  std::stringstream others(read_file(dir + "/others.pid"));
  for (std::string pid; others >> pid;) kill(std::stoi(pid), SIGTERM);
  ASSERT_TRUE(logger_gone) << "logger still running 10 s after SIGTERM";
  const std::string log = read_file(dir + "/logger.log");
  EXPECT_NE(log.find("logger: " + file), std::string::npos) << log;  // the completeness report was printed
  // Closed cleanly: h5dump (no SWMR) opens it, and rows were recorded.
  const auto dump = run_process({"h5dump", "-H", file});
  EXPECT_EQ(dump.exit_code, 0) << dump.output;
  record::H5Reader r(file);
  EXPECT_TRUE(r.recovery_note().empty()) << r.recovery_note();
  EXPECT_GT(r.rows("drive0/measurements"), 1000u);
}

/// A composed lockstep run of the default scenario with `edits` (`steps` steps)
/// on `domain`, and sim of the same: every loop table identical. `run` and
/// `dir` (run.h5, sim.h5, the logs) are left for further checks.
void composed_lockstep_equals_sim(const std::string& name, const std::string& domain, const std::string& compose,
                                  const std::vector<std::pair<std::string, std::string>>& edits, std::uint64_t steps, ProcessResult& run,
                                  std::string& dir) {
  TempScenario s{variant(name, edits)};
  dir = temp_dir(name);
  run = run_process({bin("drivebench"), "run", "--scenario", s.path, "--out", dir + "/run.h5", "--domain", domain, "--compose", compose, "--report-only"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", s.path, "--out", dir + "/sim.h5"});
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 6) << sim.output;  // a short run is too short for every window's criterion
  // Checks seq and the integer fields too, as the other equality tests do.
  expect_identical_loop_tables(dir + "/run.h5", dir + "/sim.h5", steps);
}

// The same components composed into one process (drivebench-composite) give
// the same numbers as the separate processes and as sim.
TEST(WalkingSkeleton, ComposedComponentsEqualSim) {
  ProcessResult run;
  std::string dir;
  composed_lockstep_equals_sim("compose", "45", "plant,estimator,controller,loadgen", {{"duration: 6.0", "duration: 1.0"}}, 10000, run, dir);
}

// Every component in one process, the logger included: Fast DDS delivers
// every sample within the process, the logger's callbacks queue them on the
// writer's thread, and the file is the same as sim's. Domain 139.
TEST(WalkingSkeleton, EveryComponentComposedWithTheLoggerEqualsSim) {
  ProcessResult run;
  std::string dir;
  composed_lockstep_equals_sim("compose-all", "139", "plant,estimator,controller,loadgen,logger", {{"duration: 6.0", "duration: 1.0"}}, 10000, run,
                               dir);
  if (HasFatalFailure()) return;
  EXPECT_NE(run.output.find("1 components"), std::string::npos) << run.output;  // the composite alone
  // The logger's completeness report, from inside the composite; its CPU line says whose time it is.
  const std::string log = read_file(dir + "/composite.log");
  EXPECT_TRUE(std::regex_search(log, std::regex(R"(measurements\s+10000\s+10000\s+0\s+10000\s+1\s+0)"))) << log;
  EXPECT_NE(log.find("of the composed process"), std::string::npos) << log;
}

// The shared-memory-only participant profile (drivebench.shm in
// config/qos/drivebench.xml): discovery and every sample go over shared
// memory, within the composite and to the logger in its own process.
// Domain 129.
TEST(WalkingSkeleton, SharedMemoryOnlyParticipantsRunTheComposedLoop) {
  ProcessResult run;
  std::string dir;
  composed_lockstep_equals_sim("shm-only", "129", "plant,estimator,controller,loadgen",
                               {{"duration: 6.0", "duration: 0.2"}, {"  file: ../qos/drivebench.xml", "  file: ../qos/drivebench.xml\n  participant: drivebench.shm"}},
                               2000, run, dir);
  if (HasFatalFailure()) return;
  const auto attrs = record::H5Reader(dir + "/run.h5").file_attributes();
  EXPECT_NE(attrs.count("qos_profiles") ? attrs.at("qos_profiles").find("participant=drivebench.shm") : std::string::npos, std::string::npos);
}

// Real time with the plant composed in: the estimator, controller and load
// generator step inside the plant's write of each measurement (Fast DDS
// delivers within a process on the writer's thread; Follow::RealTimeOnDelivery).
// That is structural, not a matter of speed: command k is published before the
// plant publishes measurement k+1 and the plant finds it fresh, whatever the
// machine's load. Only a step that a watchdog kick happened to run, and the
// periods before the components were ready, can be late.
// At least 99 % of the commands of a composed real-time run were published
// before the plant's next measurement, and under 1 % of the periods were late.
void expect_commands_inside_the_plants_write(const ProcessResult& run, const std::string& file) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run.output, m, std::regex(R"(late commands: (\d+) of (\d+) plant periods)"))) << run.output;
  ASSERT_EQ(std::stoull(m[2]), 10000u) << run.output;
  EXPECT_LT(std::stoull(m[1]), 100u) << "more than 1 % of the periods without a fresh command\n" << run.output;
  record::H5Reader r(file);
  const auto ms = r.read_u64("drive0/measurements", "seq");
  const auto mt = r.read_i64("drive0/measurements", "publish_time_ns");
  const auto cs = r.read_u64("drive0/inverter_command", "seq");
  const auto ct = r.read_i64("drive0/inverter_command", "publish_time_ns");
  ASSERT_GT(cs.size(), 9000u);
  std::size_t j = 0, before_next = 0, compared = 0;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    while (j < ms.size() && ms[j] <= cs[i]) ++j;  // j: the first measurement after command i's
    if (j == ms.size()) break;
    ++compared;
    if (ct[i] < mt[j]) ++before_next;
  }
  ASSERT_GT(compared, 9000u);
  EXPECT_GE(static_cast<double>(before_next), 0.99 * static_cast<double>(compared))
      << before_next << " of " << compared << " commands were published before the next measurement";
}

/// A composed real-time run of 1 s of the default scenario (with `edits`) on
/// `domain`, checked by expect_commands_inside_the_plants_write; its file is `dir`/run.h5.
void composed_realtime_run(const std::string& name, const std::string& domain, const std::string& compose,
                           std::vector<std::pair<std::string, std::string>> edits, std::string& dir) {
  edits.insert(edits.begin(), {"duration: 6.0", "duration: 1.0"});
  TempScenario s{variant(name, edits)};
  dir = temp_dir(name);
  const auto run = run_process({bin("drivebench"), "run", "--scenario", s.path, "--mode", "realtime", "--out", dir + "/run.h5", "--domain",
                                domain, "--compose", compose, "--report-only"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_commands_inside_the_plants_write(run, dir + "/run.h5");
}

TEST(WalkingSkeleton, ComposedRealtimeComponentsStepInsideThePlantsWrite) {
  std::string dir;
  composed_realtime_run("compose-rt", "80", "plant,estimator,controller,loadgen", {}, dir);
}

// Real time with every component composed, the logger included, and the
// default profiles: the logger's callbacks run inside the plant's write too,
// and the commands are still computed there. Domain 142.
TEST(WalkingSkeleton, ComposedRealtimeWithTheLoggerStepsInsideThePlantsWrite) {
  std::string dir;
  composed_realtime_run("compose-rt-all", "142", "plant,estimator,controller,loadgen,logger", {}, dir);
}

// The one-host real-time profiles (docs/performance.md, "Real time: the plant
// does not keep the period"): shared memory only, and the plant topics without
// the failover lease. They survive the switch to real time (set_mode maps only
// the lockstep and real-time defaults), the run file records them, and the
// composed loop still steps inside the plant's write. Domain 132.
TEST(WalkingSkeleton, ComposedRealtimeOnOneHostWithoutTheFailoverLease) {
  std::string dir;
  composed_realtime_run("compose-rt-onehost", "132", "plant,estimator,controller,loadgen",
                        {{"  file: ../qos/drivebench.xml", "  file: ../qos/drivebench.xml\n  participant: drivebench.shm\n"
                                                           "  plant_writer: plant.steady.writer\n  plant_reader: plant.steady.reader"}},
                        dir);
  if (::testing::Test::HasFatalFailure()) return;
  const auto attrs = record::H5Reader(dir + "/run.h5").file_attributes();
  const auto qos = attrs.count("qos_profiles") ? attrs.at("qos_profiles") : std::string();
  for (const std::string p : {"participant=drivebench.shm", "loop_writer=loop.writer", "plant_writer=plant.steady.writer", "plant_reader=plant.steady.reader"})
    EXPECT_NE(qos.find(p), std::string::npos) << p << " not in " << qos;
}

// A protection trip through the processes (over-speed: the 1400 rpm step at
// 2 s passes the 1300 rpm trip level): the plant disables the inverter at
// once, latches and publishes the fault, the currents freewheel to zero
// through the diodes, and the motor coasts per J, Cf and the brake, with no
// current and no electromagnetic torque.
TEST(WalkingSkeleton, ProtectionTripDisablesTheInverterAndTheMotorCoasts) {
  // The 1200 -> 1400 rpm step at 0.6 s crosses the 1300 rpm limit; 0.6 s of coasting follow.
  TempScenario s{variant("trip", {{"duration: 6.0", "duration: 1.2"},
                                  {"max_speed_rpm: 3000", "max_speed_rpm: 1300"},
                                  {"points: [[0, 1200], [2, 1400], [4, 1000]]", "points: [[0, 1200], [0.6, 1400]]"}})};
  const std::string dir = temp_dir("trip");
  const auto run = run_process({bin("drivebench"), "run", "--scenario", s.path, "--out", dir + "/run.h5", "--domain", "46", "--report-only"});
  ASSERT_EQ(run.exit_code, 5) << "a trip ends run with kExitFault, --report-only or not\n" << run.output;
  EXPECT_NE(run.output.find("run: TRIP: plant at step "), std::string::npos) << run.output;
  const std::string plant_log = read_file(dir + "/plant.log");
  EXPECT_NE(plant_log.find("plant trip"), std::string::npos) << plant_log;
  EXPECT_NE(plant_log.find("over-speed"), std::string::npos) << plant_log;

  record::H5Reader r(dir + "/run.h5");
  const auto faults = r.read_u64("drive0/measurements", "faults");
  const auto enabled = r.read_u64("drive0/measurements", "inverter_enabled");
  const auto ia = r.read_f64("drive0/plant_truth", "i_s_alpha"), ib = r.read_f64("drive0/plant_truth", "i_s_beta");
  const auto w = r.read_f64("drive0/plant_truth", "omega_m"), te = r.read_f64("drive0/plant_truth", "te");
  const auto tl = r.read_f64("drive0/plant_truth", "t_load");
  std::size_t trip = 0;
  while (trip < faults.size() && faults[trip] == 0) ++trip;
  ASSERT_LT(trip, faults.size()) << "no trip recorded";
  EXPECT_TRUE(faults[trip] & 2u) << "over-speed bit";
  EXPECT_GT(w[trip], 1300 * 2 * M_PI / 60 * 0.99) << "tripped at the limit (rad/s)";
  // The currents freewheel through the diodes to zero (well under 1 ms = 10
  // steps at the thesis parameters), never growing; then the stator is open.
  std::size_t open = trip;
  while (open < faults.size() && std::hypot(ia[open], ib[open]) != 0.0) ++open;
  ASSERT_LT(open, trip + 10) << "stator current still flowing 1 ms after the trip";
  for (std::size_t k = trip; k < faults.size(); ++k) {
    ASSERT_NE(faults[k], 0u) << "the fault stays latched (step " << k << ")";
    ASSERT_EQ(enabled[k], 0u) << "step " << k;
    if (k > trip) ASSERT_LE(std::hypot(ia[k], ib[k]), std::hypot(ia[k - 1], ib[k - 1]) + 1e-12) << "step " << k;
    if (k < open) continue;
    ASSERT_EQ(te[k], 0.0) << "no torque once the stator is open, step " << k;
    ASSERT_EQ(std::hypot(ia[k], ib[k]), 0.0) << "no stator current, step " << k;
  }
  // Coast-down: J dw/dt = -(t_load + Cf w), checked on the recorded trajectory while it still turns.
  const double J = 0.0023, Cf = 0.0008, dt = 1e-4;
  int checked = 0;
  for (std::size_t k = open + 1; k + 1 < w.size() && w[k + 1] > 1.0; ++k, ++checked) {
    const double dwdt = (w[k + 1] - w[k]) / dt;
    const double expected = -(0.5 * (tl[k] + tl[k + 1]) + Cf * 0.5 * (w[k] + w[k + 1])) / J;
    ASSERT_NEAR(dwdt, expected, 0.02 * std::abs(expected) + 1.0) << "step " << k;
  }
  EXPECT_GT(checked, 10);
}

TEST(Tools, CharacteristicAgreesWithTheEquivalentCircuit) {
  const auto r = run_process({bin("drivebench"), "characteristic", "--motor", source("config/motors/thesis-classic.yaml"), "--supply-v", "230",
                              "--supply-hz", "50", "--speeds", "0:1400:700", "--csv"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GE(std::count(r.output.begin(), r.output.end(), '\n'), 4) << r.output;  // header + 3 speeds
}

TEST(Tools, IdentifyReproducesTheThesisParameters) {
  const std::string out = temp_dir("identify") + "/motor.yaml";
  const auto r = run_process({bin("drivebench"), "identify", "--from-measurements", source("config/identification/thesis-measurements.yaml"),
                              "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto m = config::load_motor(out);  // the written file loads as a motor
  EXPECT_NEAR(m.Rs, 12.5, 0.01);
  EXPECT_NEAR(m.Rr, 10.64, 0.01);
  EXPECT_NEAR(m.M, 0.66, 0.005);
}
