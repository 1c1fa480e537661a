# falling_body (docs/model.md §9): constant g = 9.81 m/s^2, no drag, from rest; v = -9.81, -49.05, -147.15,
# -245.25 m/s at 1, 5, 15, 25 s (Petrovic-T Table 8.1, Tudat "falling body" tutorial).
name: falling_body
kind: falling_body
include: ../../configs/integrators/rk4.yaml
propagation:
  end_time_s: 25.0
  falling_body:
    g_mps2: 9.81
    initial_height_m: 5000.0   # any height; it falls 3065.6 m in 25 s
    initial_velocity_mps: 0.0
output:
  sample_step_s: 1.0
  times_s: [1.0, 5.0, 15.0, 25.0]
