// Fault: the estimator is killed while the controller runs sensorless
// (feedback: estimator), real time. Past
// controller.estimate_timeout_steps without a new estimate the controller
// either disables the inverter (on_missing_estimate: disable) or switches its
// speed feedback to the encoder (on_missing_estimate: encoder), and publishes
// an event either way. Judged on the recorded commands and motor state.
#include <cmath>

#include "test_faults_bench.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

struct Outcome {
  std::string dir;
  EchoedEvent event;                ///< the controller's first fault event (22 or 23)
  std::vector<EchoedEvent> events;  ///< every event of the run
  ProcessResult reset;              ///< `drivebench fault reset` after the event (disable only)
};

// Runs the default scenario sensorless (feedback: estimator) at 1 kHz, kills
// the estimator once the motor runs, waits for the controller's reaction and
// 1.5 s of steps after it, then ends the run. With `reset`, a fault reset
// follows the reaction while the estimate is still missing.
Outcome run_and_kill_estimator(const std::string& name, const std::string& domain, const std::string& reaction, bool reset) {
  Outcome o;
  o.dir = temp_dir(name);
  const std::string scenario = fault_scenario(
      o.dir, name, "60.0", 0,
      {{"feedback: encoder", "feedback: estimator\n  on_missing_estimate: " + reaction + "\n  estimate_timeout_steps: 200"}});
  auto events = echo_events(o.dir, domain);
  FaultBench b(o.dir, scenario, domain);
  const StepWatch watch(o.dir, domain);
  b.start_all({"logger", "estimator", "loadgen", "controller", "plant"});
  EXPECT_TRUE(watch.wait_for_step(2.0 / kPeriod)) << b.logs();
  b.kill_hard("estimator");
  const std::string code = reaction == "disable" ? "22" : "23";
  EXPECT_TRUE(wait_for_text(*events, "node: controller\nseverity: \\w+\ncode: " + code + "\n")) << events->output() << b.logs();
  if (reset) {
    // Bounded wait: in loaded suite runs the controller accepted the reset but
    // its answer never reached the tool (no answer in 30 s; a second tool
    // fared the same). The likely cause: the tool took the killed estimator's
    // participant id and with it its shared-memory port (docs/faults.md).
    o.reset = run_process({bin("drivebench"), "fault", "reset", "--domain", domain, "--timeout", "30"});
    EXPECT_TRUE(wait_for_text(*events, "node: controller\nseverity: INFO\ncode: 25\n", 30)) << o.reset.output << events->output() << b.logs();
  }
  EXPECT_TRUE(watch.wait_for_steps(1.5 / kPeriod)) << b.logs();
  end_run(domain);
  EXPECT_EQ(b["plant"].wait(120), 0) << b.logs();
  for (const std::string n : {"controller", "loadgen", "logger"}) EXPECT_EQ(b[n].wait(60), 0) << n << "\n" << b.logs();
  kill(events->pid, SIGINT);
  events->wait(20);
  o.events = parse_events(events->output());
  if (const auto* e = find_event(o.events, "controller", std::stoul(code))) o.event = *e;
  return o;
}

}  // namespace

// Domain 86.
TEST(FaultsEstimator, MissingEstimateDisablesTheInverter) {
  const auto o = run_and_kill_estimator("faults-estimator-disable", "86", "disable", true);
  ASSERT_FALSE(o.event.text.empty()) << "no controller event 22";
  EXPECT_EQ(o.event.severity, "ERROR");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.event.text, m, std::regex("estimate missing for (\\d+) steps \\(deadline 200\\)"))) << o.event.text;
  EXPECT_GT(std::stoul(m[1]), 200u);
  const std::uint64_t E = o.event.seq;
  // `drivebench fault reset` reaches the controller's latch (event 25); the
  // estimate is still missing, so the controller latches again (a second 22).
  ASSERT_EQ(o.reset.exit_code, 0) << o.reset.output;
  EXPECT_NE(o.reset.output.find("controller.fault_reset = 1: accepted"), std::string::npos) << o.reset.output;
  const auto* cleared = find_event(o.events, "controller", 25);
  ASSERT_NE(cleared, nullptr);
  EXPECT_GT(cleared->seq, E);
  std::size_t lost_again = 0;
  for (const auto& e : o.events) lost_again += e.node == "controller" && e.code == 22 && e.seq >= cleared->seq;
  EXPECT_EQ(lost_again, 1u) << "the reset clears the latch; the missing estimate is detected again at once";

  record::H5Reader r(o.dir + "/run.h5");
  Table cmd(r, "drive0/inverter_command", {}, {"enable"});
  Table meas(r, "drive0/measurements", {}, {"faults", "inverter_enabled"});
  Table truth(r, "drive0/plant_truth", {"omega_m"}, {});
  // Sensorless operation before the kill, then every command from the event on is "off".
  std::size_t on_before = 0, after = 0;
  for (std::size_t i = 0; i < cmd.seq.size(); ++i) {
    if (cmd.seq[i] < E) on_before += cmd.u64["enable"][i];
    if (cmd.seq[i] >= E) {
      ++after;
      ASSERT_EQ(cmd.u64["enable"][i], 0u) << "command enabled after the estimate was lost, step " << cmd.seq[i];
    }
  }
  EXPECT_GT(on_before, static_cast<std::size_t>(1.0 / kPeriod));
  EXPECT_GT(after, static_cast<std::size_t>(1.0 / kPeriod)) << "the controller went on commanding (inverter off)";
  // The plant obeys: inverter off, no plant fault (the controller disabled it), the motor slows down.
  double w_event = NAN, w_end = truth.f64["omega_m"].back();
  for (std::size_t i = 0; i < meas.seq.size(); ++i) {
    if (meas.seq[i] <= E + 2) continue;
    ASSERT_EQ(meas.u64["inverter_enabled"][i], 0u) << "step " << meas.seq[i];
    ASSERT_EQ(meas.u64["faults"][i], 0u) << "step " << meas.seq[i];
  }
  if (auto it = truth.row.find(E); it != truth.row.end()) w_event = truth.f64["omega_m"][it->second];
  EXPECT_GT(w_event, 0.5 * kRefRpm * M_PI / 30);
  EXPECT_LT(w_end, 0.5 * w_event) << "the motor did not coast down";
}

// Domain 87.
TEST(FaultsEstimator, MissingEstimateFallsBackToTheEncoder) {
  const auto o = run_and_kill_estimator("faults-estimator-encoder", "87", "encoder", false);
  ASSERT_FALSE(o.event.text.empty()) << "no controller event 23";
  EXPECT_EQ(o.event.severity, "WARNING");
  EXPECT_NE(o.event.text.find("switched to the encoder"), std::string::npos) << o.event.text;
  const std::uint64_t E = o.event.seq;

  record::H5Reader r(o.dir + "/run.h5");
  Table cmd(r, "drive0/inverter_command", {"speed_feedback"}, {"enable"});
  Table meas(r, "drive0/measurements", {"encoder_speed"}, {"inverter_enabled"});
  Table truth(r, "drive0/plant_truth", {"omega_m"}, {});
  // Before: the feedback is the estimate (it differs from the encoder); from the
  // event on: exactly the encoder speed of the same step, and the drive stays on.
  std::size_t sensorless = 0, before = 0, on_encoder = 0, after = 0;
  for (std::size_t i = 0; i < cmd.seq.size(); ++i) {
    const auto it = meas.row.find(cmd.seq[i]);
    if (it == meas.row.end()) continue;
    const double enc = meas.f64["encoder_speed"][it->second], fb = cmd.f64["speed_feedback"][i];
    if (cmd.seq[i] < E && cmd.seq[i] > 1000) {
      ++before;
      sensorless += fb != enc;
    }
    if (cmd.seq[i] >= E) {
      ++after;
      on_encoder += fb == enc;
      ASSERT_EQ(cmd.u64["enable"][i], 1u) << "step " << cmd.seq[i];
    }
  }
  EXPECT_GT(before, 0u);
  EXPECT_GT(sensorless, before * 9 / 10) << "the controller was not running on the estimate before the kill";
  EXPECT_GT(after, static_cast<std::size_t>(1.0 / kPeriod));
  EXPECT_EQ(on_encoder, after) << "every command after the fallback uses the encoder speed of its own step";
  // On the encoder the motor keeps following the reference: the mean true speed
  // of the run's last second.
  const std::uint64_t last = truth.seq.back();
  const auto final_speed = truth.mean("omega_m", std::max(E, Table::before(last, 1.0)), last);
  ASSERT_GT(final_speed.n, static_cast<std::size_t>(0.5 / kPeriod));
  EXPECT_NEAR(final_speed.value * 30 / M_PI, kRefRpm, 0.05 * kRefRpm)
      << "on the encoder the motor keeps following the reference (mean of the last second)";
}
