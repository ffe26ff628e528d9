// Faults under `drivebench run`: a component SIGKILLed while the loop runs
// must leave the fault reactions to act (docs/faults.md) -- the run goes on
// until the plant stops by itself, then reports each death by name, signal
// and step. Judged on the plant's own count, its recorded measurements and
// the events, in steps (never wall-clock time).
#include <dirent.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_faults_bench.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

/// The pid of the child of `parent` started from the binary `name` (drivebench-<component>), or -1.
pid_t child_of(pid_t parent, const std::string& name) {
  DIR* proc = opendir("/proc");
  if (!proc) return -1;
  pid_t found = -1;
  while (const dirent* e = readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0) continue;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream cmdline("/proc/" + std::to_string(pid) + "/cmdline");
    std::string argv0;
    std::getline(cmdline, argv0, '\0');
    if (argv0.size() >= name.size() && argv0.compare(argv0.size() - name.size(), name.size(), name) == 0) found = pid;
  }
  closedir(proc);
  return found;
}

/// A `drivebench run` of `scenario` in real time whose component `victim` is
/// SIGKILLed once the plant published step `kill_at`; the run must end by itself.
struct KilledRun {
  std::string dir, file;
  int exit_code = -2;
  std::string output, plant_log;
  double killed_after = NAN;  ///< the newest step the watch had seen just before the kill
};

KilledRun run_and_kill(const std::string& dir, const std::string& scenario, const std::string& domain, const std::string& victim, double kill_at,
                       const std::string& mode = "realtime", const std::vector<std::string>& env = {}) {
  KilledRun k;
  k.dir = dir;
  k.file = dir + "/run.h5";
  const StepWatch watch(dir, domain);
  BackgroundLaunch run({bin("drivebench"), "run", "--scenario", scenario, "--mode", mode, "--out", k.file, "--domain", domain},
                       dir + "/run.out", env);
  EXPECT_TRUE(watch.wait_for_step(kill_at)) << run.output();
  const pid_t pid = child_of(run.pid, "/drivebench-" + victim);
  EXPECT_GT(pid, 0) << "no " << victim << " under drivebench run";
  k.killed_after = watch.seq();
  if (pid > 0) ::kill(pid, SIGKILL);
  // A bound: the plant ends the run at the scenario's end; the components then finish.
  k.exit_code = run.finish(180);
  k.output = run.output();
  k.plant_log = read_file(dir + "/plant.log");
  return k;
}

/// The plant's final line "plant: steps=N ... faults=0xF": N and F (-1 if absent).
std::pair<long long, long long> plant_end(const std::string& plant_log) {
  std::smatch m;
  if (!std::regex_search(plant_log, m, std::regex("plant: steps=(\\d+) .* faults=0x([0-9a-f]+)"))) return {-1, -1};
  return {std::stoll(m[1]), std::stoll(m[2], nullptr, 16)};
}

/// The first step after `from` from which the plant's measurements show the
/// inverter off to the end of the recording; 0 if there is none.
std::uint64_t inverter_off_after(Table& meas, std::uint64_t from) {
  std::uint64_t off = 0;
  for (std::size_t i = 0; i < meas.seq.size(); ++i) {
    if (meas.seq[i] <= from) continue;
    if (meas.u64["inverter_enabled"][i] != 0) off = 0;
    else if (off == 0) off = meas.seq[i];
  }
  return off;
}

constexpr int kEstimateTimeout = 200;  ///< controller.estimate_timeout_steps in these tests
constexpr long long kSteps = 5000;     ///< 5 s of scenario at 1 kHz: the plant's own end of the run
/// Lockstep runs as fast as it can (about 1500 steps/s here): twice the steps,
/// so that the kill at step 1000 comes well before the end on a faster machine too.
constexpr long long kLockstepSteps = 10000;

std::string sensorless_scenario(const std::string& dir, const std::string& name, const std::string& reaction, const std::string& duration = "5.0") {
  return fault_scenario(dir, name, duration, 0,
                        {{"feedback: encoder", "feedback: estimator\n  on_missing_estimate: " + reaction +
                                                   "\n  estimate_timeout_steps: " + std::to_string(kEstimateTimeout)}});
}

}  // namespace

// Domain 180. Sensorless with on_missing_estimate: disable: the controller
// disables the inverter once the estimate is missing, the plant runs its
// scenario to the end with the motor coasting, and the run reports the death.
TEST(FaultsRun, KilledEstimatorLetsTheControllerDisableTheInverter) {
  const std::string dir = temp_dir("faults-run-estimator-disable");
  const auto k = run_and_kill(dir, sensorless_scenario(dir, "run-estimator-disable", "disable"), "180", "estimator", 2.0 / kPeriod);
  EXPECT_EQ(k.exit_code, 1) << "a component died: the run fails\n" << k.output;
  const auto [steps, faults] = plant_end(k.plant_log);
  EXPECT_EQ(steps, kSteps) << "the plant ran its scenario to the end\n" << k.plant_log << k.output;
  EXPECT_EQ(faults, 0) << "the controller disabled the inverter: no plant trip\n" << k.plant_log;

  record::H5Reader r(k.file);
  Table est(r, "drive0/estimate", {}, {});
  Table meas(r, "drive0/measurements", {}, {"inverter_enabled"});
  ASSERT_FALSE(est.seq.empty());
  const std::uint64_t D = est.seq.back();  // the estimator's last step
  // An estimate lagging more than the deadline would have made the controller react before the kill.
  EXPECT_GE(static_cast<double>(D + kEstimateTimeout), k.killed_after) << "the estimator died at the kill, not before";
  // The inverter goes off within the estimate deadline plus the command's way
  // back (the controller reacts at D + deadline + 1, the plant applies it one
  // period later), plus the longest run of periods the plant waited for a
  // fresh command (a stall of this VM delays the controller's reaction as
  // much); and it stays off.
  const std::uint64_t off = inverter_off_after(meas, D);
  ASSERT_GT(off, 0u) << "the inverter was never disabled for good after the estimator's last step " << D << "\n" << k.output;
  const long long max_late_run = plant_count(k.plant_log, "max_late_run");
  ASSERT_GE(max_late_run, 0) << k.plant_log;
  EXPECT_LE(off - D, static_cast<std::uint64_t>(kEstimateTimeout + 2 + max_late_run)) << "periods from the death to the inverter off";
  EXPECT_EQ(meas.seq.back(), static_cast<std::uint64_t>(kSteps - 1)) << "recorded to the plant's last step";

  // The report names the death, its signal and step, and the reaction.
  EXPECT_NE(k.output.find("run: estimator died (SIGKILL) at step " + std::to_string(D) + " (its last recorded estimate); controller disabled the inverter at step "),
            std::string::npos)
      << k.output;
  EXPECT_NE(k.output.find("inverter off from step " + std::to_string(off) + ", " + std::to_string(off - D) + " periods after"), std::string::npos)
      << k.output;
}

// Domain 181. The same with on_missing_estimate: encoder: the drive runs on
// to the scenario's end on the encoder speed.
TEST(FaultsRun, KilledEstimatorLetsTheControllerFallBackToTheEncoder) {
  const std::string dir = temp_dir("faults-run-estimator-encoder");
  const auto k = run_and_kill(dir, sensorless_scenario(dir, "run-estimator-encoder", "encoder"), "181", "estimator", 2.0 / kPeriod);
  EXPECT_EQ(k.exit_code, 1) << k.output;
  const auto [steps, faults] = plant_end(k.plant_log);
  EXPECT_EQ(steps, kSteps) << k.plant_log << k.output;
  EXPECT_EQ(faults, 0) << k.plant_log;

  record::H5Reader r(k.file);
  Table est(r, "drive0/estimate", {}, {});
  Table cmd(r, "drive0/inverter_command", {"speed_feedback"}, {"enable"});
  Table meas(r, "drive0/measurements", {"encoder_speed"}, {"inverter_enabled"});
  Table truth(r, "drive0/plant_truth", {}, {});
  ASSERT_FALSE(est.seq.empty());
  const std::uint64_t D = est.seq.back();
  // From D + deadline + 1 on, every command is enabled and runs on the encoder speed of its step.
  std::size_t after = 0, on_encoder = 0;
  for (std::size_t i = 0; i < cmd.seq.size(); ++i) {
    if (cmd.seq[i] <= D + kEstimateTimeout + 1) continue;
    const auto it = meas.row.find(cmd.seq[i]);
    if (it == meas.row.end()) continue;
    ++after;
    on_encoder += cmd.f64["speed_feedback"][i] == meas.f64["encoder_speed"][it->second];
    ASSERT_EQ(cmd.u64["enable"][i], 1u) << "step " << cmd.seq[i];
  }
  EXPECT_GT(after, static_cast<std::size_t>(1.0 / kPeriod)) << "the drive ran on after the fallback\n" << k.output;
  EXPECT_EQ(on_encoder, after);
  EXPECT_EQ(truth.seq.back(), static_cast<std::uint64_t>(kSteps - 1)) << "recorded to the plant's last step";
  // How well the motor then follows the reference is judged by
  // FaultsEstimator.MissingEstimateFallsBackToTheEncoder (the same reaction);
  // over this run's whole remaining 2.7 s the stalls of a loaded VM (100
  // periods of a held duty) swing the speed too far for a mean to say it.

  EXPECT_NE(k.output.find("run: estimator died (SIGKILL) at step " + std::to_string(D) + " (its last recorded estimate); controller fell back to the encoder at step "),
            std::string::npos)
      << k.output;
}

// Domain 182. The logger is not on the loop's path: the loop completes every
// step, and the run reports the loss with the rows the file kept.
TEST(FaultsRun, KilledLoggerLetsTheLoopFinishAndTheRunReportsTheRowsKept) {
  const std::string dir = temp_dir("faults-run-logger");
  const auto k = run_and_kill(dir, fault_scenario(dir, "run-logger-kill", "5.0", 0), "182", "logger", 2.0 / kPeriod);
  EXPECT_EQ(k.exit_code, 1) << "the recording is incomplete: the run fails\n" << k.output;
  const auto [steps, faults] = plant_end(k.plant_log);
  EXPECT_EQ(steps, kSteps) << "the loop completed all its steps\n" << k.plant_log << k.output;
  EXPECT_EQ(faults, 0) << k.plant_log;
  for (const std::string n : {"controller", "estimator", "loadgen"})
    EXPECT_NE(read_file(dir + "/" + n + ".log").find(n + ": steps="), std::string::npos) << n << " did not finish";

  record::H5Reader r(k.file);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  ASSERT_FALSE(seq.empty());
  EXPECT_LT(seq.back(), static_cast<std::uint64_t>(kSteps - 1)) << "the killed logger recorded the whole run?";
  const std::string kept = "run: logger died (SIGKILL) at step " + std::to_string(seq.back()) + " (its last recorded row); the file keeps " +
                           std::to_string(seq.size()) + " rows of drive0/measurements (steps " + std::to_string(seq.front()) + "-" +
                           std::to_string(seq.back()) + "); the loop finished after " + std::to_string(kSteps) + " periods (the plant's count)";
  EXPECT_NE(k.output.find(kept), std::string::npos) << kept << "\n" << k.output;
}

// Domain 183. Lockstep: the controller awaits each estimate by seq, so a dead
// estimator stalled the loop until the controller and the plant gave up
// (FATAL 10 and 1, exit 4) with the inverter on. Now the controller stops
// waiting after half the peer timeout (event 28) and the estimate counts as
// missing from there, as in real time: exactly the deadline's steps later the
// inverter is off, and the loop goes on. Not asserted: that it reaches the
// scenario's end. About 4 060 steps after the estimator's death the loop
// stalls: its dead reliable readers stay matched until its participant's lease
// expires (20 s), and the keep-all writers of the measurements and the
// reference block once 4 096 samples wait for their acknowledgment; the plant
// then ends with FATAL 1, the inverter off (docs/faults.md).
TEST(FaultsRun, LockstepKilledEstimatorLetsTheControllerDisableTheInverter) {
  const std::string dir = temp_dir("faults-run-lockstep-estimator");
  // 10 s of peer timeout: the controller gives up after 5 s, the plant would after 10 s.
  const auto k = run_and_kill(dir, sensorless_scenario(dir, "run-lockstep-estimator", "disable", "10.0"), "183", "estimator", 1000, "lockstep",
                              {"DRIVEBENCH_PEER_TIMEOUT=10"});
  EXPECT_EQ(k.exit_code, 1) << k.output;
  const auto [steps, faults] = plant_end(k.plant_log);
  EXPECT_GT(steps, 0) << "the plant ended on its own\n" << k.plant_log << k.output;
  EXPECT_EQ(faults, 0) << k.plant_log;

  record::H5Reader r(k.file);
  Table est(r, "drive0/estimate", {}, {});
  Table meas(r, "drive0/measurements", {}, {"inverter_enabled"});
  ASSERT_FALSE(est.seq.empty());
  const std::uint64_t D = est.seq.back();
  ASSERT_LT(D, static_cast<std::uint64_t>(kLockstepSteps - kEstimateTimeout - 10)) << "killed too late to judge";
  // Lockstep loses no step: the controller's step G waits for the missing
  // estimate G - 1 and gives up on it (event 28); its last estimate G - 2 is
  // the estimator's last one, recorded (D) or still on its way to the logger
  // at the kill. The estimate's age passes the deadline at step G + 199, whose
  // command is "off"; the plant's next measurement shows it: exactly.
  const auto node = r.read_strings("drive0/events", "node");
  const auto code = r.read_u64("drive0/events", "code");
  const auto eseq = r.read_u64("drive0/events", "seq");
  std::uint64_t G = 0;
  for (std::size_t i = 0; i < node.size(); ++i)
    if (node[i] == "controller" && code[i] == 28 && G == 0) G = eseq[i];
  ASSERT_GT(G, 0u) << "no controller event 28\n" << k.output;
  EXPECT_GE(G, D + 2);
  EXPECT_LE(G, D + 3) << "the controller gave up on an estimate the estimator never published";
  const std::uint64_t off = inverter_off_after(meas, D);
  ASSERT_GT(off, 0u) << "the inverter was never disabled for good after the estimator's last step " << D << "\n" << k.output;
  EXPECT_EQ(off, G + kEstimateTimeout) << "steps from the controller's give-up to the inverter off";
  EXPECT_GE(meas.seq.back(), off + 500) << "the loop went on after the reaction\n" << k.output;
  EXPECT_EQ(meas.seq.back() + 1, meas.seq.size()) << "lockstep: every step up to the last recorded";
  EXPECT_NE(k.output.find("run: estimator died (SIGKILL) at step " + std::to_string(D) + " (its last recorded estimate); controller stopped waiting for the estimate at step " +
                          std::to_string(G) + " (event 28); controller disabled the inverter at step " + std::to_string(off - 1) + " (event 22); inverter off from step " +
                          std::to_string(off)),
            std::string::npos)
      << k.output;
}
