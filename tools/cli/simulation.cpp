#include "simulation.hpp"

#include <array>
#include <chrono>
#include <optional>

#include "drivebench/core/drive_inputs.hpp"
#include "drivebench/core/fault_reaction.hpp"
#include "drivebench/dds/participant.hpp"
#include "drivebench/dds/recording.hpp"

namespace drivebench::cli {

using dds::LoopTopic;

SimulationResult simulate(const config::ScenarioConfig& scenario, const std::string& out) {
  config::ScenarioConfig s = scenario;
  config::set_mode(s, config::TimingMode::Lockstep);
  const bool record_file = !out.empty();
  core::Plant plant(s.plant);
  auto estimator = core::make_speed_estimator(s.estimator, s.controller_motor);
  auto controller = core::make_drive_controller(s.controller, s.controller_motor);
  core::FaultReaction reaction(s.fault_reaction);  // as in drivebench-controller: a plant fault holds the strategy at rest
  core::ScenarioPlayer player(s.player);
  const double dt = s.control_period;
  // Run-time feedback changes scheduled by the scenario (controller.feedback_switch), as in drivebench-controller.
  core::FeedbackSwitch feedback_switch(config::feedback_switch_config(s));
  const bool estimator_needs_reference = s.estimator.direction == core::EstimatorConfig::Direction::FromReference;

  std::optional<record::H5Writer> file;
  if (record_file) {
    file.emplace(dds::create_run_file(out, s, "drivebench sim", /*swmr=*/false));
    file->start();
  }
  std::vector<record::Cell> cells;
  std::array<std::uint32_t, static_cast<int>(LoopTopic::Count)> decimation{};
  for (int t = 0; t < static_cast<int>(LoopTopic::Count); ++t) decimation[t] = dds::record_decimation(s, static_cast<LoopTopic>(t));
  auto rec = [&](LoopTopic t, const auto& m) {
    if (!dds::recorded_step(m.header().seq(), decimation[static_cast<int>(t)])) return;
    dds::record_cells(m, cells);
    file->append(static_cast<int>(t), cells);
  };

  core::EstimatorOutput estimate_prev;   // estimate of step k-1 as the controller receives it
  double reference_prev = 0.0;           // reference of step k-1
  double load_prev = 0.0;                // load command of step k-1
  double load_speed_prev = 0.0;          // dynamometer speed demand of step k-1
  const std::uint64_t steps = s.steps();
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto h = dds::make_header(k, k, t);
    auto m = dds::to_msg(plant.measure(), h);
    auto tr = dds::to_msg(plant.truth(), h);
    m.header().publish_time_ns(dds::monotonic_ns());
    tr.header().publish_time_ns(m.header().publish_time_ns());
    const auto meas = dds::from_msg(m);

    // Estimator process.
    const double est_ref = (estimator_needs_reference && k > 0) ? reference_prev : 0.0;
    auto e = dds::to_msg(estimator->step(core::estimator_input(meas, est_ref), dt), h);
    // Load generator process.
    const auto scen = player.step({m.header().sim_time(), m.encoder_speed()}, dt);
    auto ref = dds::reference_to_msg(scen.speed_reference, h);
    auto load = dds::load_to_msg(scen.load_torque, h, scen.load_speed);
    // Controller process: measurement k, estimate and reference of step k-1.
    core::FeedbackSources sources{meas.encoder_speed, estimate_prev.omega_m, true, k > 0, estimate_prev.valid, k > 0 ? 1u : 0u};
    if (auto change = feedback_switch.step(t, sources, *controller); change && change->changed)
      reaction.select_feedback(feedback_switch.active() == core::SpeedFeedback::Estimator);
    const auto fr = reaction.step({k, m.faults(), k > 0, k > 0 ? k - 1 : 0});
    auto in = core::controller_input(meas, reference_prev, fr.use_estimate ? estimate_prev.omega_m : meas.encoder_speed);
    in.run = fr.run;
    in.feedback_estimated = fr.use_estimate;
    auto cmd = dds::to_msg(controller->step(in, dt), in, h);
    // Plant process.
    core::PlantInput pin;
    pin.inverter = dds::from_msg(cmd);
    pin.load_torque = load_prev;  // the brake follows the load command of step k-1
    pin.imposed_speed = load_speed_prev;  // so does the dynamometer
    plant.step(pin, dt);

    const std::int64_t now = dds::monotonic_ns();
    for (auto* hdr : {&e.header(), &ref.header(), &load.header(), &cmd.header()}) hdr->publish_time_ns(now);
    if (record_file) {
      rec(LoopTopic::Measurements, m);
      rec(LoopTopic::PlantTruth, tr);
      rec(LoopTopic::Estimate, e);
      rec(LoopTopic::InverterCommand, cmd);
      rec(LoopTopic::LoadCommand, load);
      rec(LoopTopic::Reference, ref);
    }
    estimate_prev = dds::from_msg(e);
    reference_prev = ref.speed();
    load_prev = load.torque();
    load_speed_prev = load.speed();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (file) file->close();
  return {steps, wall};
}

}  // namespace drivebench::cli
