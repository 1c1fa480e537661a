# V2 mav_two_stage_gravity_turn (docs/model.md §9): as V1 until 10 s; theta = 90 - 1.5 deg/s (t - 10 s),
# psi = 45 deg for 10 <= t < 70 s (theta reaches 0 at burnout). Stage 1 (5300 N, Isp 328.6 s)
# burns 0-70 s; at 70 s the mass drops by the 25 kg stage-1 inert mass; coast 70-480 s; stage 2
# (2700 N, Isp 328.6 s) burns 480-530 s along V_G (gravity turn); coast to t = 600 s.
name: mav_two_stage_gravity_turn
kind: ascent
include:
  - ../../configs/mars.yaml
  - ../../configs/atmosphere/mars_gram_2005_fit.yaml
  - ../../configs/aerodynamics/mav_cd.yaml
  - ../../configs/integrators/rkf78.yaml
launch:
  latitude_deg: 21.0
  longitude_deg: 74.5
  altitude_m: -600.0
vehicle:
  payload_kg: 0.0
  initial_mass_kg: 227.0
  stages:
    - name: stage1
      inert_kg: 25.0          # dropped at 70 s (separation defaults to the end of its burn)
      thrust_n: 5300.0
      isp_s: 328.6
    - name: stage2
      inert_kg: 0.0           # never separated: its mass is part of initial_mass_kg
      thrust_n: 2700.0
      isp_s: 328.6
burns:
  - {stage: 1, start_s: 0.0, duration_s: 70.0}
  - {stage: 2, start_s: 480.0, duration_s: 50.0}
guidance:
  phases:
    - {name: vertical_rise, until_s: 10.0, steering: vertical}
    - name: pitch_program
      until_s: 70.0
      steering: angles
      elevation_deg: {t_s: [10.0, 70.0], deg: [90.0, 0.0]}    # -1.5 deg/s
      azimuth_deg: 45.0
    - name: gravity_turn
      steering: along_ground_velocity
propagation:
  stop_at: time
  end_time_s: 600.0
integrator:
  tolerance: 1.0e-12
output:
  sample_step_s: 1.0
