#include "drivebench/core/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivebench/core/encoder.hpp"
#include "drivebench/core/induction_motor.hpp"
#include "drivebench/core/inverter.hpp"
#include "drivebench/core/powder_brake.hpp"

namespace drivebench::core {

namespace {

MotorParameters with_reflected_inertia(const PlantConfig& c) {
  if (!(c.mechanics.reflected_inertia >= 0.0) || !std::isfinite(c.mechanics.reflected_inertia))
    throw std::invalid_argument("Plant: mechanics.reflected_inertia must be finite and >= 0 kg m^2 (got " +
                                std::to_string(c.mechanics.reflected_inertia) + ")");
  MotorParameters m = c.motor;
  m.J += c.mechanics.reflected_inertia;
  return m;
}

const PlantConfig& checked(const PlantConfig& c) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("Plant: " + what); };
  if (c.substeps < 1) bad("substeps must be >= 1 (got " + std::to_string(c.substeps) + ")");
  if (!(c.protection.max_current > 0.0)) bad("protection.max_current must be > 0 A (got " + std::to_string(c.protection.max_current) + ")");
  if (!(c.protection.max_speed > 0.0)) bad("protection.max_speed must be > 0 rad/s (got " + std::to_string(c.protection.max_speed) + ")");
  if (c.protection.command_timeout_steps < 0)
    bad("protection.command_timeout_steps must be >= 0 (got " + std::to_string(c.protection.command_timeout_steps) + ")");
  const auto errors = validate(c.motor);
  if (!errors.empty()) {
    std::string msg = "invalid motor parameters:";
    for (const auto& e : errors) msg += " " + e + ";";
    bad(msg);
  }
  return c;
}

int sign(double x) { return (x > 0.0) - (x < 0.0); }

}  // namespace

struct Plant::Impl {
  explicit Impl(const PlantConfig& c)
      : config(checked(c)),
        motor(with_reflected_inertia(c)),
        inverter(c.inverter),
        encoder(c.encoder.pulses_per_rev, c.encoder.speed_window),
        brake(c.load.max_torque, c.load.time_constant),
        sensors(c.sensors) {}

  void reset() {
    motor.reset();
    motor.set_speed_held(false);
    inverter.reset();
    encoder.reset(0.0);
    brake.reset();
    t = 0.0;
    faults = 0;
    enabled = false;
    missed_in_row = 0;
    rejected = 0;
    missed = 0;
    last_command = InverterCommand{};
    v_s_mean = AlphaBeta::Zero();
    t_load = 0.0;
    sensors.reset(Abc::Zero(), Abc::Zero(), config.inverter.vdc);
    update_measurement();
  }

  void update_measurement() {
    const auto r = sensors.sample(motor.stator_current(), inverse_clarke(v_s_mean), config.inverter.vdc);
    meas.i_abc = r.i_abc;
    meas.v_abc = r.v_abc;
    meas.v_dc = r.vdc;
    meas.encoder_count = encoder.count();
    meas.encoder_speed = encoder.speed();
    meas.inverter_enabled = enabled;
    meas.faults = faults;
  }

  bool over_current() const {
    const Abc i = inverse_clarke(motor.stator_current());
    return i.cwiseAbs().maxCoeff() > config.protection.max_current;
  }

  void step(const PlantInput& in, double dt);

  PlantConfig config;
  InductionMotor motor;
  Inverter inverter;
  Encoder encoder;
  PowderBrake brake;
  Sensors sensors;
  double t = 0.0;
  std::uint32_t faults = 0;
  bool enabled = false;
  int missed_in_row = 0;
  std::uint64_t rejected = 0, missed = 0;
  InverterCommand last_command;
  AlphaBeta v_s_mean = AlphaBeta::Zero();
  double t_load = 0.0;
  PlantMeasurement meas;
};

void Plant::Impl::step(const PlantInput& in, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("Plant::step: dt must be finite and > 0 s");
  if (in.fault_reset) faults = 0;

  // Command selection: a missing command holds the last valid one until the
  // timeout; an invalid one is never integrated.
  InverterCommand cmd = in.inverter;
  if (!in.command_fresh) {
    ++missed;
    ++missed_in_row;
    cmd = last_command;
    const int limit = config.protection.command_timeout_steps;
    if (limit > 0 && missed_in_row >= limit) faults |= kFaultCommandTimeout;
  } else {
    missed_in_row = 0;
    if (Inverter::valid(cmd)) {
      last_command = cmd;
    } else {
      ++rejected;
      faults |= kFaultBadCommand;
      cmd.enable = false;
    }
  }
  const bool was_enabled = enabled;
  enabled = cmd.enable && faults == 0;
  if (enabled) inverter.latch(cmd, t);
  if (!enabled && was_enabled) motor.open_stator();

  const bool imposed = config.mechanics.imposed_speed;
  if (imposed) {
    if (!std::isfinite(in.imposed_speed)) throw std::invalid_argument("Plant::step: imposed_speed must be finite");
    InductionMotorState x = motor.state();
    x.omega_m = in.imposed_speed;
    motor.set_state(x);
  }
  const bool is_brake = config.load.kind == LoadModelConfig::Kind::PowderBrake;
  const double cf = motor.parameters().Cf;
  const int n = config.substeps;
  const double h = dt / n;
  AlphaBeta v_sum = AlphaBeta::Zero();

  for (int j = 0; j < n; ++j) {
    const double tj = t + j * h;
    const double w0 = motor.state().omega_m;
    const double te = motor.torque();
    // Load torque for this sub-step (positive opposes positive speed).
    bool hold = imposed;
    if (imposed) {
      t_load = te - cf * w0;
    } else if (is_brake) {
      brake.update(in.load_torque, h);
      const double drive = te - cf * w0;
      hold = brake.holds(w0, drive);
      t_load = brake.torque(w0, drive);
    } else {
      t_load = in.load_torque;
    }
    motor.set_speed_held(hold);
    const AlphaBeta i_s0 = motor.stator_current();
    AlphaBeta v_s;
    if (enabled) {
      v_s = clarke(inverter.phase_voltages(tj, h, inverse_clarke(i_s0)));
      motor.integrate(v_s, t_load, h);
    } else {
      // Open stator: the terminal voltage is the back-EMF d psi_s / dt.
      const AlphaBeta psi0 = motor.state().psi_s;
      motor.integrate_open_stator(t_load, h);
      v_s = (motor.state().psi_s - psi0) / h;
    }
    v_sum += v_s;
    if (sensors.filtering()) sensors.advance(i_s0, inverse_clarke(v_s), config.inverter.vdc, h);
    // The brake stops the shaft but never drives it through zero speed.
    if (is_brake && !hold && w0 != 0.0 && sign(motor.state().omega_m) != sign(w0)) {
      InductionMotorState x = motor.state();
      x.omega_m = 0.0;
      motor.set_state(x);
    }
    // Protections, checked on every sub-step.
    if (std::fabs(motor.state().omega_m) > config.protection.max_speed) faults |= kFaultOverSpeed;
    if (enabled && over_current()) faults |= kFaultOverCurrent;
    if (enabled && faults != 0) {
      enabled = false;
      motor.open_stator();
    }
  }
  motor.set_speed_held(false);
  // Dynamometer: report the torque that holds the speed at the end of the period.
  if (imposed) t_load = motor.torque() - cf * motor.state().omega_m;
  v_s_mean = v_sum / n;
  t += dt;
  encoder.sample(motor.state().theta_m, dt);
  update_measurement();
}

Plant::Plant(const PlantConfig& config) : impl_(std::make_unique<Impl>(config)) { impl_->reset(); }
Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

void Plant::reset() { impl_->reset(); }
PlantMeasurement Plant::measure() const { return impl_->meas; }
void Plant::step(const PlantInput& input, double dt) { impl_->step(input, dt); }
const PlantConfig& Plant::config() const { return impl_->config; }

PlantTruth Plant::truth() const {
  const Impl& s = *impl_;
  PlantTruth tr;
  const auto& x = s.motor.state();
  tr.omega_m = x.omega_m;
  tr.theta_m = x.theta_m;
  tr.te = s.motor.torque();
  tr.t_load = s.t_load;
  tr.psi_s = x.psi_s;
  tr.psi_r = x.psi_r;
  tr.i_s = s.motor.stator_current();
  tr.i_r = s.motor.rotor_current();
  tr.v_s = s.v_s_mean;
  tr.t = s.t;
  tr.inverter_enabled = s.enabled;
  tr.rejected_commands = s.rejected;
  tr.missed_commands = s.missed;
  return tr;
}

}  // namespace drivebench::core
