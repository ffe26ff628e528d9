# Thesis Fig 4.14 (section 4.4.3): sensorless DTC (MESOGI-FLL) at a fixed
# 1200 rpm while the powder-brake torque steps 0.5 -> 1 -> 1.5 -> 2 N m
# (here every 3 s). The reference is constant, so the speed criterion judges
# the whole run after the first settle time, load-step dips included.
# DTC sends switching states: the plant's inverter model is `switching`.
# sim time: ~2-3.5 s wall for the 12 s (drivebench sim, Release, 2-core dev box, 3.5-6x real time)
# measured (drivebench sim, fast path + kp 0.2/ki 6): PASS, max 1.66 %, mean 0.19 %, estimator 0.58 % (was FAIL 10.2 % / 2.1 %: FLL-lagged feedback, start in reverse)
name: dtc-load-steps
description: Sensorless DTC at 1200 rpm, brake 0.5/1/1.5/2 N m (thesis Fig 4.14), MESOGI-FLL feedback
duration: 12.0
control_period: 1.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: switching, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}

estimator:
  type: mesogi_fll        # Table 4.2 defaults: k 0.8, Gamma 50, 30 Hz DC cut-off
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
  dtc: {flux_band: 0.02, torque_band: 0.3, magnetisation_time: 0.2, speed_kp: 0.2, speed_ki: 6.0}

reference:
  speed_rpm: {type: constant, value: 1200}

load:
  torque: {type: steps, points: [[0, 0.5], [3, 1.0], [6, 1.5], [9, 2.0]]}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0
  estimator_error_percent: 2.0

# drivebench reproduce: what the thesis shows (THESIS-NOTES.md) and the bound we hold ours to
# (issue 6: within 1 % of 1200 rpm under the steps, back within 0.5 s of each).
thesis:
  figure: Fig 4.14
  title: sensorless DTC at 1200 rpm, brake 0.5 -> 2 N m
  criteria:
    max_speed_error_percent: {thesis: "holds 1200 rpm (issue 6: 1 %)", max: 1.0}
    load_step_recovery_s: {thesis: "recovers (issue 6: 0.5 s into 1 %)", max: 0.5, band_percent: 1.0}
    estimator_error_percent: {thesis: "MESOGI-FLL estimate follows"}   # bound: criteria.estimator_error_percent
    torque_ripple_pp_nm: {thesis: "-"}
    torque_ripple_rms_nm: {thesis: "-"}
    current_thd_percent: {thesis: "-"}
    switching_frequency_hz: {thesis: "-"}
