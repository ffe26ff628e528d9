# Automatic identification run ("ID run") against the emulated bench:
#   tools/drivebench identify --config config/scenarios/commissioning.yaml --launch-plant --out motor.yaml
# or against a plant already running elsewhere (emulator or hardware bridge),
# started with the environment DRIVEBENCH_PEERS=commissioning:
#   tools/drivebench identify --config config/scenarios/commissioning.yaml --plant-domain 7 --out motor.yaml
# drivebench identify reads only the nameplate of the motor (here the plant's
# own file; pass --motor NAMEPLATE.yaml for another): the equivalent circuit,
# J and Cf come from the measurements.
# The plant is the thesis bench with realistic sensors: noise on every
# channel and 12-bit ADCs. The scenario's duration bounds the run (the
# sequence needs up to ~15 s; the coast-down usually ends earlier).
name: commissioning
description: Automatic identification run (DC, standstill injection, no-load sweep, coast-down) against the emulated bench
duration: 16.0
control_period: 2.0e-4
motor: ../motors/thesis-classic.yaml

plant:
  substeps: 4
  inverter: {model: averaged, vdc: 560}
  encoder: {pulses_per_rev: 4096, speed_window: 0.002}
  load: {model: powder_brake, max_torque: 10, time_constant: 0.01}
  protection: {max_current: 12, max_speed_rpm: 3000}
  sensors:
    current: {noise_rms: 0.02, adc_bits: 12, adc_range: 20}
    voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 800}
    dc_voltage: {noise_rms: 1.0, adc_bits: 12, adc_range: 1000}

# Not used by the identification run (it replaces the controller and the load
# generator), but a scenario always names a reference.
reference:
  speed_rpm: {type: constant, value: 0}

commissioning:
  dc_time: 1.0                        # s; current regulated to dc_current (0: rated peak)
  injection_frequencies: [2, 10, 50]  # Hz, single-axis injection at standstill, brake holding
  brake_torque: 2.0                   # N m asked of the brake during the standstill tests
  ramp_time: 1.5                      # s, V/f run-up to the rated frequency
  no_load_voltages: [1.0, 0.85, 0.7, 0.55]  # of the rated voltage
  settle_time: 0.5
  no_load_periods: 10
  coast_end_fraction: 0.4
  coast_max_time: 6.0
  limits: {max_current: 4.0, max_speed_rpm: 1700, standstill_speed_rpm: 20}
