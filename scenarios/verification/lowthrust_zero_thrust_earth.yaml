# VandenBroeck §6.6 / Fig. 6.5: the GTOC3 Earth orbit without thrust, 10 years; analytic Kepler reference.
# State representation usm7 (the thesis's TSI-USM); --set propagation.lowthrust.state=cartesian
# for the Cartesian form, --set integrator.method=dopri87 for RK8(7).
name: lowthrust_zero_thrust_earth
kind: lowthrust
body:
  name: sun
  mu_m3ps2: 1.32712440018e20   # GTOC3 value; the 1.3271244e20 of VandenBroeck §6.8.2 is wrong (docs/model.md §12)
  radius_m: 6.957e8            # IAU nominal solar radius: only for the altitude column
  rotation_rate_radps: 0.0
propagation:
  end_time_s: 315576000.0      # 10 Julian years, 10 x 365.25 x 86400 s (VandenBroeck §7.3.3)
  lowthrust:
    state: usm7
    initial_orbit:             # GTOC3 Earth elements, theta = 0 (VandenBroeck Table 6.8/7.1)
      semi_major_axis_m: 1.495960829265199e+11
      eccentricity: 1.671681163160e-2
      inclination_deg: 0.8854353079654e-3
      raan_deg: 175.40647696473
      arg_periapsis_deg: 287.61577546182
      true_anomaly_deg: 0.0
    spacecraft:                # GTOC3 SC01/SC02 (VandenBroeck Table 2.1)
      initial_mass_kg: 2000.0
      isp_s: 3000.0
    thrust:
      law: none
integrator:
  method: tsi
  order: 20                    # the thesis's default K = 20
  tolerance: 1.0e-13
  step_s: 100.0
  atol_position_m: 1.0e-6
  atol_velocity_mps: 1.0e-9
  atol_mass_kg: 1.0e-9
  max_step_s: 1.0e7
output:
  sample_step_s: 864000.0      # 10 days
