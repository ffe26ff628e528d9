# Thesis Fig 3.14 (section 3.6.2.4): V/f reduced-speed operation, from
# 1000 rpm down in 100 rpm steps every 2 s to 300 rpm, sensorless SOGI-FLL,
# 1 N m powder brake. The thesis' fixed-slip drive drew about 5 A at 700 rpm
# (twice rated): this scenario requires the speed-adaptive slip limit
# (controller.vf.adaptive_slip_limit, current_limit 1.5 x rated peak = 3.03 A)
# to keep the peak stator current below 3.5 A over the whole run, transients
# included (limit + ~15 % for the step transients).
# The FLL starts at 1 Hz (f_init_hz), since the motor starts at rest: with the
# 50 Hz default the sensorless drive applies 50 Hz at standstill at t = 0 and
# the start inrush alone reaches 9.3 A.
# sim time: ~3 s wall for the 16 s (drivebench sim, Release, 2-core dev box; 12 s when the box was loaded)
# The estimator uses slip_law: torque_flux (eq. 4.17-4.22 on the one phase's current and voltage
# phasors): the thesis' fixed slip s = 0.02 reads high at 1 N m and low speed, where the slip
# pulsation stays ~3.3 rad/s while 0.02 omega_s is 1.7 rad/s at 400 rpm.
# Result: PASS, max / mean error 400 rpm 0.26 / 0.10 %, 300 rpm 0.98 / 0.33 %, peak 2.81 A
# (ctest ThesisScenario.vf-reduced-speed).
name: vf-reduced-speed
description: V/f reduced speed 1000 -> 300 rpm in 100 rpm steps (thesis Fig 3.14), sensorless SOGI-FLL, peak current < 3.5 A
duration: 16.0
control_period: 1.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: averaged, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}
  # Realistic sensors, as in the DTC scenarios: 12-bit ADCs, white
  # noise, and a current offset of 0.5 % of the rated current peak (0.01 A)
  # per phase, signs alternating so that Clarke does not cancel it.
  sensors:
    current: {offset: [0.01, -0.01, 0.01], noise_rms: 0.02, adc_bits: 12, adc_range: 20}
    voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 800}
    dc_voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 1000}

estimator: {type: sogi_fll, phase: a, k: 0.4, gamma: 40, slip_law: torque_flux, f_init_hz: 1}

controller:
  type: vf
  feedback: estimator
  max_current: 6
  vf: {adaptive_slip_limit: true, current_limit: 0}   # 0 = 1.5 x rated current peak

reference:
  speed_rpm:
    type: steps
    points: [[0, 1000], [2, 900], [4, 800], [6, 700], [8, 600], [10, 500], [12, 400], [14, 300]]

load:
  torque: {type: constant, value: 1.0}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0
  max_current: 3.5

# drivebench reproduce: what the thesis shows (docs/thesis.md) and the bound we hold ours to.
thesis:
  figure: Fig 3.14
  title: V/f reduced speed 1000 -> 300 rpm
  criteria:
    steady_current_a: {thesis: "about 5 A at 700 rpm (fixed slip)", max: 3.5}
    peak_current_a: {thesis: "about 5 A (twice rated)"}   # bound: criteria.max_current
    max_speed_error_percent: {thesis: "holds each step down to 300 rpm"}
    current_thd_percent: {thesis: "-"}
