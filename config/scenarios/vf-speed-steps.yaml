# Thesis Fig 3.8: scalar V/f control, variable speed 1200 / 1400 / 1000 rpm at
# 0 / 2 / 4 s, with a constant powder-brake load. The default scenario of
# `tools/drivebench demo`.
name: vf-speed-steps
description: V/f speed steps 1200/1400/1000 rpm (thesis Fig 3.8), encoder feedback, 1 N m brake
duration: 6.0              # s
control_period: 1.0e-4     # s (10 kHz)
mode: lockstep
drive: drive0
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: averaged, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}

estimator:
  type: sogi_fll
  phase: a
  k: 0.4
  gamma: 40
  fixed_slip: 0.02

controller:
  type: vf
  feedback: encoder
  max_current: 6

reference:
  speed_rpm: {type: steps, points: [[0, 1200], [2, 1400], [4, 1000]]}

load:
  torque: {type: constant, value: 1.0}

qos:
  file: ../qos/drivebench.xml

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0

# drivebench reproduce: what the thesis shows (docs/thesis.md) and the bound we hold ours to.
thesis:
  figure: Fig 3.8
  title: V/f variable speed 1200 / 1400 / 1000 rpm
  criteria:
    max_speed_error_percent: {thesis: "follows each step (no number given)"}   # bound: criteria.speed_tracking_percent
    estimator_error_percent: {thesis: "SOGI-FLL fixed-slip estimate follows", max: 2.0}
    current_thd_percent: {thesis: "-"}
    switching_frequency_hz: {thesis: "-"}
