# Thesis Table 2.4, "FIR" identification: for parameter-mismatch runs.
motor:
  name: thesis-fir
  rated_power_w: 550
  rated_voltage_v: 230
  rated_current_a: 1.43
  rated_speed_rpm: 1390
  rated_frequency_hz: 50
  pole_pairs: 2
  Rs: 11.95
  Rr: 10.45
  Ls: 0.69
  Lr: 0.69
  M: 0.64
  J: 0.0023
  Cf: 0.0008
