# Thesis Figs 3.9 / 3.13: V/f drive with the EV as its load over the NEDC
# (1180 s), the cycle scaled so that its 120 km/h maximum maps to the motor's
# rated 1390 rpm (scale_to_rated; through R = 0.23 m, gr = 2 of the vehicle
# file that is about x0.5). Encoder feedback.
# The load is the vehicle's road load (rolling + aero, flat road) from the
# measured speed. The plant load model is `ideal` (signed torque): the vehicle
# load is a signed quantity. Inertia emulation is off: at the scaled NEDC's
# 0.52 m/s^2 the car's 1.1 kg m^2 would ask ~5 N m at the shaft, above the
# 0.55 kW motor's ~3.8 N m rating.
# Reference is ramps: the speed criterion judges only the cruise holds of
# at least settle_time (2 % band after 1 s).
# sim time: 650 s wall measured (1.8x real time, loaded 2-core dev box); minutes, run it once, not in CI
name: vf-vehicle-nedc
description: V/f with the thesis EV road load over the NEDC scaled to rated speed, encoder feedback, ideal load
duration: 1180.0
control_period: 1.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: averaged, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: ideal}
  protection: {max_current: 12, max_speed_rpm: 3000}

estimator: {type: sogi_fll, phase: a, k: 0.4, gamma: 40, fixed_slip: 0.02}

controller:
  type: vf
  feedback: encoder
  max_current: 6

reference:
  drive_cycle: {name: nedc, scale_to_rated: true, start: 0}

load:
  vehicle: {file: ../vehicles/thesis-80kg.yaml, emulate_inertia: false}

criteria:
  speed_tracking_percent: 2.0
  settle_time: 1.0

# drivebench reproduce: what the thesis shows (docs/thesis.md) and the bound we hold ours to.
thesis:
  figure: Fig 3.9 / 3.13
  title: V/f with the EV road load over the NEDC
  long: true                # about 11 min of sim: reproduce --skip-long skips it
  criteria:
    max_speed_error_percent: {thesis: "tracks the cruise holds"}
    rms_speed_error_percent_rated: {thesis: "tracks the NEDC", max: 3.0}
