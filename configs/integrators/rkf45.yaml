# Runge-Kutta-Fehlberg 4(5), adaptive.
integrator:
  method: rkf45
  tolerance: 1.0e-10
  step_s: 0.1            # initial step
  atol_position_m: 1.0e-6
  atol_velocity_mps: 1.0e-9
  atol_mass_kg: 1.0e-9
