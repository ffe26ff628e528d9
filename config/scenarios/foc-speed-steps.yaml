# Field-oriented control on the thesis' Fig 3.8 speed steps (1200 / 1400 /
# 1000 rpm at 0 / 2 / 4 s, 1 N m brake), the reference strategy to compare
# with vf-speed-steps and the DTC scenarios.
name: foc-speed-steps
description: FOC speed steps 1200/1400/1000 rpm, encoder feedback, 1 N m brake
duration: 6.0
control_period: 1.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: averaged, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}

controller:
  type: foc
  feedback: encoder
  max_current: 6

reference:
  speed_rpm: {type: steps, points: [[0, 1200], [2, 1400], [4, 1000]]}

load:
  torque: {type: constant, value: 1.0}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0
