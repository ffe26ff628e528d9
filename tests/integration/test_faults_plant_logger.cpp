// Faults of the plant and of the logger in a real-time run.
//  - Plant killed: the controller commands the inverter off once no measurement
//    came for controller.measurement_timeout_steps periods (200: a loaded VM stalls
//    processes for tens of ms), then, after
//    --peer-timeout without one, it, the estimator and the load generator
//    report the plant lost and exit with code 5, and so does the logger; its file stays readable
//    while it still runs (SWMR) and after it closed it.
//  - Logger killed: the loop does not depend on it; the run completes without
//    a trip and every other component exits 0.
#include <cmath>
#include <map>
#include <memory>

#include "test_faults_bench.hpp"

using namespace drivebench;
using namespace drivebench::testing;

// Domain 88.
TEST(FaultsPlant, KilledPlantStopsControllerEstimatorAndLoadgenAndTheFileStaysValid) {
  const std::string dir = temp_dir("faults-plant");
  const std::string domain = "88";
  auto events = echo_events(dir, domain);
  FaultBench b(dir, fault_scenario(dir, "plant-kill", "30.0", kCommandTimeoutSteps, {{"max_current: 6", "max_current: 6\n  measurement_timeout_steps: 200"}}),
               domain);
  b.extra_env = {"DRIVEBENCH_PEER_TIMEOUT=3"};
  const StepWatch watch(dir, domain);
  b.start_all({"logger", "estimator", "loadgen", "controller", "plant"});
  ASSERT_TRUE(watch.wait_for_step(1.5 / kPeriod)) << b.logs();
  b.kill_hard("plant");

  // Every component that follows the plant gives up the same way: exit code 5, FATAL 26.
  for (const std::string n : {"controller", "estimator", "loadgen"}) {
    EXPECT_EQ(b[n].wait(60), 5) << n << "\n" << b.logs();
    EXPECT_TRUE(wait_for_text(*events, "node: " + n + "\nseverity: FATAL\ncode: 26\n")) << n << "\n" << events->output();
  }
  // The logger's SWMR file is readable while it may still run...
  {
    record::H5Reader live(dir + "/run.h5");
    EXPECT_GT(live.rows("drive0/measurements"), 1000u);
  }
  // ...and the logger ends on the lost plant like the others, its file closed.
  EXPECT_EQ(b["logger"].wait(60), 5) << b.logs();
  EXPECT_TRUE(wait_for_text(*events, "node: logger\nseverity: FATAL\ncode: 26\n")) << events->output();
  kill(events->pid, SIGINT);
  events->wait(20);

  const auto ev = parse_events(events->output());
  // The newest measurement-lost event: a stall of the VM at start-up can raise one
  // at step 0 too (seen in a clean-clone run); the controller recovers from it.
  const auto* lost = find_last_event(ev, "controller", 24);
  const auto* gone = find_event(ev, "controller", 26);
  ASSERT_NE(lost, nullptr) << events->output();
  ASSERT_NE(gone, nullptr) << events->output();
  EXPECT_NE(lost->text.find("no measurement for 200 control periods"), std::string::npos) << lost->text;
  EXPECT_NE(gone->text.find("plant lost"), std::string::npos) << gone->text;
  EXPECT_EQ(gone->severity, "FATAL");
  for (const std::string n : {"estimator", "loadgen"}) {
    const auto* e = find_event(ev, n, 26);
    ASSERT_NE(e, nullptr) << n << "\n" << events->output();
    EXPECT_NE(e->text.find("plant lost: no measurement for"), std::string::npos) << e->text;
  }

  record::H5Reader r(dir + "/run.h5");
  Table meas(r, "drive0/measurements", {}, {});
  Table cmd(r, "drive0/inverter_command", {}, {"enable"});
  ASSERT_FALSE(meas.seq.empty());
  ASSERT_FALSE(cmd.seq.empty());
  const std::uint64_t last_meas = *std::max_element(meas.seq.begin(), meas.seq.end());
  EXPECT_GE(last_meas, static_cast<std::uint64_t>(1.5 / kPeriod));
  // The controller's last word: inverter off, for the step after the last
  // measurement it saw (lost->seq). The loop topics are best effort in real
  // time, so the logger may miss that one sample; whatever it recorded after
  // step lost->seq must be exactly that command. The SIGKILL can also land
  // between the sends of the plant's last write: the controller saw
  // measurement lost->seq, the logger did not (seen once, 1526 against 1525).
  EXPECT_LE(lost->seq, last_meas + 1);
  std::size_t last_words = 0;
  for (std::size_t i = 0; i < cmd.seq.size(); ++i) {
    if (cmd.seq[i] <= lost->seq) continue;
    ++last_words;
    EXPECT_EQ(cmd.seq[i], lost->seq + 1) << "a command after the controller stopped commanding";
    EXPECT_EQ(cmd.u64["enable"][i], 0u) << "the controller's last command must disable the inverter";
  }
  EXPECT_LE(last_words, 1u);
  EXPECT_NE(lost->text.find("inverter disable commanded"), std::string::npos) << lost->text;
}

// Domain 81. A plant that gives up before its first step (here: a peer it
// waits for never reports) publishes FAULT and waits for it to be
// acknowledged; the estimator, controller and load generator, ready and
// waiting for step 0, end on it with an error instead of a "steps=0" success
// (or, when the FAULT never reached them, waiting for ever). Lockstep.
TEST(FaultsPlant, PlantThatFaultsBeforeStepZeroEndsItsFollowersWithAnError) {
  const std::string dir = temp_dir("faults-plant-start");
  const std::string scen = short_scenario(dir, "0.1");
  const std::vector<std::string> env{"DRIVEBENCH_PEERS=estimator,controller,loadgen", "DRIVEBENCH_DOMAIN=81"};
  std::map<std::string, std::unique_ptr<Background>> procs;
  for (const std::string n : {"estimator", "controller", "loadgen"})
    procs[n] = std::make_unique<Background>(std::vector<std::string>{bin("drivebench-" + n), "--config", scen}, dir + "/" + n + ".log", env);
  // The plant also waits for a "ghost" peer, which never comes.
  procs["plant"] = std::make_unique<Background>(std::vector<std::string>{bin("drivebench-plant"), "--config", scen, "--ready-timeout", "8"},
                                                dir + "/plant.log", std::vector<std::string>{"DRIVEBENCH_PEERS=estimator,controller,loadgen,ghost", "DRIVEBENCH_DOMAIN=81"});
  EXPECT_EQ(procs["plant"]->wait(60), 4) << procs["plant"]->output();
  EXPECT_NE(procs["plant"]->output().find("peers not ready within 8 s: ghost (no status)"), std::string::npos) << procs["plant"]->output();
  for (const std::string n : {"estimator", "controller", "loadgen"}) {
    auto& p = *procs[n];
    EXPECT_EQ(p.wait(60), 4) << n << "\n" << p.output();
    EXPECT_NE(p.output().find("the plant ended before step 0 reached this component: plant FAULT (peers not ready: ghost (no status))"),
              std::string::npos)
        << n << "\n" << p.output();
    EXPECT_NE(p.output().find(n + ": steps=0"), std::string::npos) << n << "\n" << p.output();
  }
}

// Domain 82. Lockstep: a plant SIGKILLed mid-run reports nothing, and a
// lockstep follower does not judge a slow plant by its silence. Once no writer
// of measurements is matched (the killed participant's lease expired), the
// estimator, controller and load generator report the plant lost (FATAL 26)
// and exit 5, as in real time, instead of waiting for ever.
TEST(FaultsPlant, LockstepPlantKilledMidRunEndsItsFollowers) {
  const std::string dir = temp_dir("faults-plant-lockstep");
  const std::string domain = "82";
  const std::string scen = short_scenario(dir, "20.0");  // a bound: the plant is killed long before
  const std::vector<std::string> env{"DRIVEBENCH_PEERS=estimator,controller,loadgen", "DRIVEBENCH_DOMAIN=" + domain};
  auto events = echo_events(dir, domain);
  const StepWatch watch(dir, domain);
  std::map<std::string, std::unique_ptr<Background>> procs;
  for (const std::string n : {"estimator", "controller", "loadgen", "plant"})
    procs[n] = std::make_unique<Background>(std::vector<std::string>{bin("drivebench-" + n), "--config", scen}, dir + "/" + n + ".log", env);
  ASSERT_TRUE(watch.wait_for_step(2000)) << procs["plant"]->output();
  ::kill(procs["plant"]->pid, SIGKILL);
  EXPECT_EQ(procs["plant"]->wait(20), -1);
  for (const std::string n : {"estimator", "controller", "loadgen"}) {
    auto& p = *procs[n];
    EXPECT_EQ(p.wait(90), 5) << n << "\n" << p.output();
    EXPECT_TRUE(wait_for_text(*events, "node: " + n + "\nseverity: FATAL\ncode: 26\n")) << n << "\n" << events->output();
  }
  kill(events->pid, SIGINT);
  events->wait(20);
}

// Domain 89.
TEST(FaultsLogger, KilledLoggerLeavesTheLoopRunning) {
  const std::string dir = temp_dir("faults-logger");
  const std::string domain = "89";
  // command_timeout_steps: 0: on the loaded 2-core VM a stall of 10 periods
  // trips the plant with or without a logger; over-current/over-speed still count.
  // 60 s is a bound: the run is ended 1.5 s of steps after the kill.
  FaultBench b(dir, fault_scenario(dir, "logger-kill", "60.0", 0), domain);
  const StepWatch watch(dir, domain);
  b.start_all({"logger", "estimator", "loadgen", "controller", "plant"});
  ASSERT_TRUE(watch.wait_for_step(1.0 / kPeriod)) << b.logs();
  b.kill_hard("logger");
  const double killed_at = watch.seq();
  ASSERT_TRUE(watch.wait_for_step(killed_at + 1.5 / kPeriod)) << b.logs();
  end_run(domain);

  ASSERT_EQ(b["plant"].wait(120), 0) << b.logs();
  for (const std::string n : {"controller", "estimator", "loadgen"}) EXPECT_EQ(b[n].wait(60), 0) << n << "\n" << b.logs();
  const std::string plant = b["plant"].output();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(plant, m, std::regex("plant: steps=(\\d+) late_commands=(\\d+) max_late_run=(\\d+) overruns=\\d+ max_behind_us=\\d+ faults=0x([0-9a-f]+)"))) << plant;
  EXPECT_GE(static_cast<double>(std::stoull(m[1])), killed_at + 1.5 / kPeriod) << "the loop ran on after the kill";
  EXPECT_EQ(m[4].str(), "0") << "no trip: " << plant;
  // The late-command count is printed for a qualitative comparison with a run
  // whose logger lives (README, Faults); no bound: it depends on the machine's load.
  std::printf("logger killed: plant late commands %s of %s steps, longest run %s\n", m[2].str().c_str(), m[1].str().c_str(), m[3].str().c_str());
  EXPECT_NE(b["controller"].output().find("controller: steps="), std::string::npos);
}
