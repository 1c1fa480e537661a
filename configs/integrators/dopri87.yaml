# Dormand-Prince 8(7) (RK8(7)13M), adaptive.
integrator:
  method: dopri87
  tolerance: 1.0e-10
  step_s: 1.0            # initial step
  atol_position_m: 1.0e-6
  atol_velocity_mps: 1.0e-9
  atol_mass_kg: 1.0e-9
