# Low-speed limit of sensorless DTC (issue 6; the thesis stops at 200 rpm,
# Fig 4.13, and reports its estimator failing at very low speed): MESOGI-FLL
# feedback, realistic sensors, 50 % of rated torque on the powder brake
# (rated 0.55 kW / 1390 rpm = 3.78 N m -> 1.9 N m), reference stepping down
# 800 -> 600 -> 500 -> 400 -> 300 -> 250 -> 200 -> 150 rpm every 3 s. Each hold is
# judged after 1 s in the 2 % band; the lowest speed held is read from the
# per-window table that `sim` prints. The issue's target is a hold below
# 200 rpm, so this scenario fails until the estimator gets there. Only the
# speed band is judged (the estimator error is printed per hold).
# measured (drivebench sim, 2-core dev VM, 7.7 s wall): lowest speed held = 200 rpm, on all four
#   noise seeds tried (docs/estimators.md, "Low-speed sensorless DTC: the changes").
#   800 0.80 %, 600 0.79 %, 500 0.77 %, 400 0.83 %, 300 1.31 %, 250 1.17 %, 200 1.52 %, 150 2.71 %;
#   estimator error 0.4 / 0.4 / 0.5 / 0.6 / 0.8 / 1.1 / 1.4 / 2.7 %
#   (before the low-speed settings: 400 rpm held, 300 rpm 15.2 %, 250 rpm 19.2 %, 200 rpm lost)
name: dtc-low-speed-sweep
description: Sensorless DTC at 50 % load stepping down 800 to 150 rpm, the lowest speed held within 2 %
duration: 24.0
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
  # full scale, 0.1 A, is not held: 5.6-5.9 % at 800 rpm, 3.1-3.4 % at 250 rpm.)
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
  speed_blend_tau: 0.5
  # Low-noise, offset-free fast path and a bias that learns only in steady
  # state (speed_estimator.hpp, flux_estimator.hpp; docs/estimators.md,
  # "Low-speed sensorless DTC"): two low-pass stages of 1 + 2 ms, the rotor
  # flux's DC removed, the blend gated on both estimates being steady.
  fast_speed_tau: 0.002
  fast_prefilter_tau: 0.001
  fast_dc_rejection_hz: 2.0
  speed_blend_gate: 0.005

controller:
  type: dtc
  feedback: estimator
  max_current: 6
  # speed PI retuned on the fast estimate (kp 0.3 limit-cycles, 0.15 dips more)
  # Below 500 rpm the speed PI gains shrink (kp x s, ki x s^2, s >= 0.5) and
  # the feedback notch acts only above 20 Hz (drive_controller.hpp, DtcConfig).
  dtc: {speed_kp: 0.2, speed_ki: 6.0, feedback_notch_k: 0.5, feedback_notch_min_hz: 20, gain_schedule_rpm: 500, gain_schedule_min_scale: 0.5}

reference:
  speed_rpm: {type: steps, points: [[0, 800], [3, 600], [6, 500], [9, 400], [12, 300], [15, 250], [18, 200], [21, 150]]}

load:
  torque: {type: constant, value: 1.9}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0
