# Thesis Fig 4.14 (section 4.4.3): sensorless DTC (MESOGI-FLL) at a fixed
# 1200 rpm while the powder-brake torque steps 0.5 -> 1 -> 1.5 -> 2 N m
# (here every 3 s). The reference is constant, so the speed criterion judges
# the whole run after the first settle time, load-step dips included.
# DTC sends switching states: the plant's inverter model is `switching`.
# sim time: ~2-3.5 s wall for the 12 s (drivebench sim, Release, 2-core dev box, 3.5-6x real time)
# measured, ideal sensors (fast path + kp 0.2/ki 6): PASS, max 1.66 %, mean 0.19 %, estimator 0.58 %
# measured, realistic sensors below + feedback notch + kp 0.4/ki 16 (drivebench sim, 2-core dev VM):
#   PASS, max 1.27 %, mean 0.20 %, estimator 1.38 %. Issue 6's 1 % band: between steps the speed
#   stays within 1 %; the 1 -> 1.5 and 1.5 -> 2 N m steps dip 1.08 / 1.27 % and are back within
#   1 % after 0.047 / 0.028 s (< 0.5 s), the 0.5 -> 1 N m step stays within 0.88 %.
#   (kp 0.4/ki 10: 0.92 % over the whole run; kp 0.2/ki 6: 1.77 %.) The criterion below stays the
#   2 % band judged over the whole run, dips included.
# measured with the fast-path DC rejection, prefilter, blend gate and the DTC observer fix: PASS,
#   max 0.91 %, estimator 0.21 %, torque ripple 1.71 N m p-p (was 2.6); the dips reach 0.91-1.17 %
#   over four noise seeds.
# measured with the current-offset calibration, vector voltages and kp 0.5 (2026-12-18): PASS,
#   max 0.74 %, estimator 0.14 %; four noise seeds (20240719, 1, 2, 3) 0.74-0.96 % (issue 6's 1 %
#   held on each), four more (4, 5, 42, 7) 0.85-1.18 %; with 0.1 A offsets 0.91 % (default seed).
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
  type: mesogi_fll        # Table 4.2 defaults: k 0.8, Gamma 50, 30 Hz DC cut-off
  phase: a
  harmonics: [5, 7, 11]
  direction: signals
  # Fast path (speed_estimator.hpp): rotor-flux rotation speed for transients,
  # the MESOGI-FLL estimate for the steady state (Gamma-limited FLL lag alone
  # left the speed loop ~no phase margin: +-120 rpm swings).
  speed_blend_tau: 0.2
  # Low-noise, offset-free fast path and a bias that learns only in steady
  # state (speed_estimator.hpp, flux_estimator.hpp; docs/estimators.md,
  # "Low-speed sensorless DTC"): two low-pass stages of 1 + 2 ms, the rotor
  # flux's DC removed, the blend gated on both estimates being steady.
  fast_speed_tau: 0.002
  fast_prefilter_tau: 0.001
  fast_dc_rejection_hz: 2.0
  speed_blend_gate: 0.005
  # Current offsets calibrated with the inverter off before the start (the DTC
  # does the same), and the measured voltage decoded to the applied inverter
  # vector (docs/estimators.md, "Low-speed sensorless DTC: offsets, voltage
  # noise and the FLL's DC cut-off"): a less noisy estimate, so kp 0.5.
  offset_calibration_time: 0.1
  voltage_vectors: true

controller:
  type: dtc
  feedback: estimator
  max_current: 6
  # speed PI retuned on the fast estimate (without the notch kp 0.3 limit-cycles, 0.15 dips more);
  # with the notch kp 0.4 dipped least; ki 16 so that the IRS-mismatch run, same gains, passes
  # (ki 10: here 0.92 %, there 2.08 %). With the offset calibration and the vector voltages the
  # estimate is less noisy and kp 0.5 dips less (four seeds 0.74-0.96 %; kp 0.6: 0.84-0.90 %, but
  # 0.7 limit-cycles at 3.5-4.5 %, too close; kp 0.5 without the aids: 0.86-1.18 %).
  dtc: {flux_band: 0.02, torque_band: 0.3, magnetisation_time: 0.2, speed_kp: 0.5, speed_ki: 16.0, feedback_notch_k: 0.5, offset_calibration_time: 0.1}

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
