# Low-speed limit of sensorless DTC (issue 6; the thesis stops at 200 rpm,
# Fig 4.13, and reports its estimator failing at very low speed): MESOGI-FLL
# feedback, realistic sensors, 50 % of rated torque on the powder brake
# (rated 0.55 kW / 1390 rpm = 3.78 N m -> 1.9 N m), reference stepping down
# 800 -> 600 -> 500 -> 400 -> 300 -> 250 -> 200 rpm every 3 s. Each hold is
# judged after 1 s in the 2 % band; the lowest speed held is read from the
# per-window table that `sim` prints. The issue's target is a hold below
# 200 rpm, so this scenario fails until the estimator gets there. Only the
# speed band is judged (the estimator error is printed per hold).
# measured (drivebench sim, 2-core dev VM, 4.8 s wall): lowest speed held = 400 rpm.
#   800 0.89 %, 600 1.08 %, 500 1.76 %, 400 1.76 %, 300 15.2 %, 250 19.2 %, 200 lost (263 %);
#   estimator error 1.9 / 2.8 / 5.6 / 4.1 / 6.3 / 9.6 / 273 %
name: dtc-low-speed-sweep
description: Sensorless DTC at 50 % load stepping down 800 to 200 rpm, the lowest speed held within 2 %
duration: 21.0
control_period: 1.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: switching, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}
  # Realistic sensors (issue 6): 12-bit ADCs, white noise, and a current
  # offset of 0.5 % of the rated current peak (2.02 A: 0.01 A) per phase,
  # signs alternating so that Clarke does not cancel it. (0.5 % of the 20 A
  # full scale, 0.1 A, is not yet held: the estimator's rotor-flux fast path
  # ripples +-25 % at the stator frequency; see README.)
  sensors:
    current: {offset: [0.01, -0.01, 0.01], noise_rms: 0.02, adc_bits: 12, adc_range: 20}
    voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 800}
    dc_voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 1000}

estimator:
  type: mesogi_fll
  phase: a
  harmonics: [5, 7, 11]
  direction: signals
  # Fast path (speed_estimator.hpp): rotor-flux rotation speed for transients,
  # the MESOGI-FLL estimate for the steady state (Gamma-limited FLL lag alone
  # left the speed loop ~no phase margin: +-120 rpm swings).
  speed_blend_tau: 0.2
  fast_speed_tau: 0.001

controller:
  type: dtc
  feedback: estimator
  max_current: 6
  # speed PI retuned on the fast estimate (kp 0.3 limit-cycles, 0.15 dips more)
  dtc: {speed_kp: 0.2, speed_ki: 6.0, feedback_notch_k: 0.5}

reference:
  speed_rpm: {type: steps, points: [[0, 800], [3, 600], [6, 500], [9, 400], [12, 300], [15, 250], [18, 200]]}

load:
  torque: {type: constant, value: 1.9}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0
