# Thesis motor, Table A.1 ("classic" column of Table 2.4): 0.55 kW, 230/400 V
# star, per phase of the star equivalent. SI units unless the key says.
motor:
  name: thesis-classic
  rated_power_w: 550
  rated_voltage_v: 230        # RMS, phase
  rated_current_a: 1.43       # RMS, phase (star, 400 V)
  rated_speed_rpm: 1390
  rated_frequency_hz: 50
  pole_pairs: 2
  Rs: 12.5                    # ohm
  Rr: 10.64                   # ohm, referred to the stator
  Ls: 0.71                    # H
  Lr: 0.71                    # H
  M: 0.66                     # H
  J: 0.0023                   # kg m^2
  Cf: 0.0008                  # N m s/rad
