# VandenBroeck §6.1 (Table 6.1): thrust without gravity. Constant 0.15 N along the initial velocity
# (tangential, so a fixed inertial direction), constant mass 2000 kg (a = 7.5e-5 m/s^2),
# v0 = 1000 m/s, d0 = 0, 10 years: v = 24668.2 m/s, d = 4 050 133 941 600 m.
# With --set propagation.lowthrust.spacecraft.constant_mass=false the mass flows (rocket equation).
name: lowthrust_no_gravity
kind: lowthrust
body:
  name: sun
  mu_m3ps2: 1.32712440018e20   # GTOC3 value; the 1.3271244e20 of VandenBroeck §6.8.2 is wrong (docs/model.md §12)
  radius_m: 6.957e8            # IAU nominal solar radius: only for the altitude column
  rotation_rate_radps: 0.0
propagation:
  end_time_s: 315576000.0
  lowthrust:
    state: cartesian
    gravity: false
    initial_state:
      position_m: [0.0, 0.0, 0.0]
      velocity_mps: [1000.0, 0.0, 0.0]
    spacecraft:
      initial_mass_kg: 2000.0
      isp_s: 3000.0
      constant_mass: true
    thrust:
      law: constant
      tangential_n: 0.15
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
