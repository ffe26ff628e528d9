# The thesis' light EV (Table A.2), used as the bench load and for the NEDC
# drive cycle. Maps to drivebench::core::VehicleParameters; SI units, in the
# key names where not dimensionless.
vehicle:
  name: thesis-80kg
  mass_kg: 80                   # m (> 0)
  wheel_radius_m: 0.23          # R (> 0)
  rolling_resistance: 0.015     # Kr, dimensionless (>= 0)
  drag_coefficient: 0.2         # Cd, dimensionless (>= 0)
  frontal_area_m2: 0.6          # A (>= 0)
  air_density_kg_m3: 1.2        # rho (>= 0)
  gear_ratio: 2                 # gr = motor speed / wheel speed (> 0)
  drivetrain_efficiency: 0.95   # eta in (0, 1]: shaft torque / eta when motoring, * eta when regenerating
  gravity_m_s2: 9.81            # g (> 0)
  headwind_m_s: 0               # wind against the direction of travel (any sign)
  rolling_speed_epsilon_m_s: 0.05   # rolling resistance fades to 0 below this |V| (> 0)
  # Road grade in percent (rise/run x 100) against distance (m) or time (s);
  # a profile like the scenarios' (kind constant | steps | ramps). Flat by default.
  grade:
    axis: distance              # distance | time
    kind: constant
    value: 0
  # Optional inertia emulation on the bench (the load adds (J_veh/eta - J_motor) dOmega/dt,
  # J_veh = delta m R^2/gr^2 = 1.11 kg m^2 here, delta = 1.04 + 0.0025 gr^2).
  emulate_inertia: false
  motor_inertia_kg_m2: 0.0023   # the bench motor's own J, subtracted (>= 0)
  acceleration_filter_time_constant_s: 0.1   # derivative filter of the measured speed (> 0)
