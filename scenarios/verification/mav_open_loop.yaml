# V1 mav_open_loop (docs/model.md §9): the model (Mars, Mars-GRAM 2005 fit, Whitehead C_D, S = 0.091 m^2),
# one engine 5300 N, Isp 328.6 s, m0 = 227 kg, from the pad at Nili Fossae.
# theta = 90 deg for t < 10 s; 90 - 1.5 deg/s (t - 10 s) for 10 <= t < 30 s; 60 deg after;
# psi = 45 deg. Propagate to t = 60 s.
name: mav_open_loop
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
    - name: engine
      inert_kg: 0.0           # single stage, never separated: all mass is in initial_mass_kg
      thrust_n: 5300.0
      isp_s: 328.6
burns:
  - {stage: 1, start_s: 0.0, duration_s: 60.0}
guidance:
  phases:
    - {name: vertical_rise, until_s: 10.0, steering: vertical}
    - name: pitch_over
      until_s: 30.0
      steering: angles
      elevation_deg: {t_s: [10.0, 30.0], deg: [90.0, 60.0]}   # -1.5 deg/s
      azimuth_deg: 45.0
    - name: constant_pitch
      steering: angles
      elevation_deg: 60.0
      azimuth_deg: 45.0
propagation:
  stop_at: time
  end_time_s: 60.0
integrator:
  tolerance: 1.0e-12
output:
  sample_step_s: 1.0
