# Runge-Kutta-Fehlberg 7(8), adaptive: the default propagator of the baseline.
integrator:
  method: rkf78
  tolerance: 1.0e-10
  step_s: 1.0            # initial step
  atol_position_m: 1.0e-6
  atol_velocity_mps: 1.0e-9
  atol_mass_kg: 1.0e-9
