# Thesis Table 2.4, "IRS" identification: for parameter-mismatch runs.
motor:
  name: thesis-irs
  rated_power_w: 550
  rated_voltage_v: 230
  rated_current_a: 1.43
  rated_speed_rpm: 1390
  rated_frequency_hz: 50
  pole_pairs: 2
  Rs: 11.89
  Rr: 7.66
  Ls: 0.629
  Lr: 0.629
  M: 0.578
  J: 0.0023
  Cf: 0.0008
