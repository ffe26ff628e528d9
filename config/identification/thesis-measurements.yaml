# Classical identification tests of the thesis' motor (section 2.3), input of
#   drivebench identify --from-measurements config/identification/thesis-measurements.yaml [--out motor.yaml]
# Star-connected motor; powers are three-phase totals as read on the power
# analyser; voltages and currents RMS. Units are in the key names.
# Each key maps to a field of drivebench::core::IdentificationMeasurements
# (named after the colon in the comments); error messages name that field.
identification:
  name: thesis-classic              # name given to the identified motor
  dc_test:                          # two-phase DC test, eq. 2.17: Rs = E / (2 I)
    voltage_v: 62                   # : dc_voltage, E across two phases in series
    current_a: 2.48                 # : dc_current
  no_load_test:                     # eq. 2.18/2.19: Ls = 3 U^2 / (Q0 omega)
    voltage_v: 230                  # : no_load_voltage, phase RMS
    reactive_power_var: 662         # : no_load_reactive_power  (gives Ls = 0.763 H)
    frequency_hz: 50                # : frequency (also used by the blocked-rotor test)
    stator_inductance_measured_h: 0.71  # : stator_inductance_measured, optional (LCR meter); used when present
  no_load_sweep:                    # Table 2.1: P_f = P0 - Rs I0^2 fitted against V0^2 by least squares
    - {voltage_v: 30,  current_a: 0.29,  power_w: 24}    # : no_load_sweep[i].voltage/.current/.power
    - {voltage_v: 50,  current_a: 0.31,  power_w: 36}
    - {voltage_v: 80,  current_a: 0.433, power_w: 51}
    - {voltage_v: 120, current_a: 0.67,  power_w: 72}
    - {voltage_v: 160, current_a: 0.953, power_w: 94}
    - {voltage_v: 200, current_a: 1.387, power_w: 122}
    - {voltage_v: 220, current_a: 1.71,  power_w: 145}
  # : mechanical_loss, optional. The fit of the table gives ~33 W (0.00167 V0^2 + 33);
  # the thesis uses 21 W for J. Remove the key to use the fit's intercept.
  mechanical_loss_w: 21
  blocked_rotor_test:               # eq. 2.20-2.26: Req = Pcc/Icc^2, Rr = Req - Rs,
                                    # Leq = Qcc/(3 omega (Icc/sqrt3)^2), M = sqrt(Ls^2 - Leq Ls)
    voltage_v: 57.5                 # : blocked_voltage (reported only)
    current_a: 2.48                 # : blocked_current
    power_w: 142.33                 # : blocked_power
    reactive_power_var: 185.5       # : blocked_reactive_power
  deceleration_test:                # eq. 2.31/2.32: J = P_mec / (omega dOmega/dt), Cf = J / dt
    speed_rad_s: 157                # : deceleration_speed, mechanical
    slope_rad_s2: 57.12             # : deceleration_slope, magnitude of dOmega/dt at that speed
    interval_s: 2.75                # : deceleration_interval (14.95 s - 12.2 s in Fig 2.7)
