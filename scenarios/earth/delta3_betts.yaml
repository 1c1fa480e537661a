# Delta III launch of Betts (2010), Practical Methods for Optimal Control and Estimation Using
# Nonlinear Programming, 2nd ed., SIAM, Example 6.15: nine strap-on solids (six at lift-off,
# three at their burnout), a first stage burning 261 s, a second stage burning the rest.
#
# This file PROPAGATES the published vehicle with a simple steering guess (vertical rise, a
# pitch-over to the east, then along the ground velocity): `trajopt propagate` on it shows the
# element-group bookkeeping (lift-off 301454 kg, casings dropped at 75.2 s and 150.4 s, stage-1
# dry mass at 261 s). The optimisation of the example (target orbit by elements, maximum final
# mass, free second-stage cutoff, linear-tangent steering) needs keys that do not exist yet.
#
# Data (Betts, and the same problem in GPOPS-II, PSOPT `examples/launch`):
#   Earth: mu = 3.986012e14 m^3/s^2, R = 6378145 m, omega = 7.29211585e-5 rad/s, no J2
#     (Betts' own constants, not configs/bodies/earth.yaml's IERS values; set below).
#   Atmosphere rho = 1.225 exp(-h / 7200 m); drag C_D = 0.5 on S = 4 pi m^2, along -V_G.
#   Vehicle (masses kg, thrust N, times s; Isp = T tau / (m_prop g0), here to full precision so
#   that every element runs dry exactly at its burn time):
#     solid booster x 9: 19290 each (17010 propellant, 2280 casing), 628500 N, 75.2 s, 283.33 s
#     stage 1: 104380 (95550 propellant, 8830 dry), 1083100 N, 261 s, 301.69 s
#     stage 2: 19300 (16820 propellant, 2480 dry), 110094 N, <= 700 s, 467.21 s
#     payload 4164; lift-off mass 301454.
#   Target at the second-stage cutoff t_f (free, <= 961 s): a = 24361140 m, e = 0.7308,
#     i = 28.5 deg, RAAN = 269.8 deg, argument of periapsis = 130.5 deg (in the frame whose x axis
#     passes through the launch meridian at t = 0: launch longitude 0 here).
#   Published optimum (free steering): m(t_f) = 7529.71 kg at t_f = 924.14 s. Since stage 2 burns
#     at a constant rate, m(t_f) only depends on its burn time: 663.14 s gives 7529.7 kg.
name: delta3_betts
kind: ascent
include:
  - ../../configs/bodies/earth.yaml
  - ../../configs/integrators/rkf78.yaml

body:                          # Betts' constants
  mu_m3ps2: 3.986012e14
  radius_m: 6378145.0
  rotation_rate_radps: 7.29211585e-5
  j2: 0.0

atmosphere:
  model: exponential
  exponential:
    surface_density_kgpm3: 1.225
    scale_height_m: 7200.0     # no temperature_k: Mach is not needed with a constant C_D

aerodynamics:
  model: constant
  cd: 0.5
  reference_area_m2: 12.566370614359172   # 4 pi

launch:                        # Cape Canaveral latitude, at rest on the rotating Earth
  latitude_deg: 28.5
  longitude_deg: 0.0
  altitude_m: 0.0

vehicle:
  payload_kg: 4164.0
  stages:
    - name: stage1
      inert_kg: 8830.0
      propellant_kg: 95550.0
      thrust_n: 1083100.0
      isp_s: 301.6877640001453
      element_groups:
        - {name: solids_ground, count: 6, thrust_n: 628500.0, isp_s: 283.3336350218602,
           propellant_kg: 17010.0, inert_kg: 2280.0}
        - {name: solids_air, count: 3, thrust_n: 628500.0, isp_s: 283.3336350218602,
           propellant_kg: 17010.0, inert_kg: 2280.0, after_group: 1}
    - name: stage2
      inert_kg: 2480.0
      propellant_kg: 16820.0
      thrust_n: 110094.0
      isp_s: 467.2131137105495

burns:
  - {stage: 1, start_s: 0.0, duration_s: 261.0}
  - {stage: 2, start_s: 261.0, duration_s: 663.14}   # the published optimum's cutoff

# A steering guess, not the optimum: it ends 1876 km up, climbing at 23 deg with 6.1 km/s
# (the target's periapsis is 180 km), with the published final mass 7529.7 kg.
guidance:
  phases:
    - {name: vertical_rise, until_s: 10.0, steering: vertical}
    - {name: pitch_over, until_s: 20.0, steering: angles, elevation_deg: 87.0, azimuth_deg: 90.0}
    - {name: gravity_turn, steering: along_ground_velocity}

propagation:
  end_time_s: 924.14

output:
  sample_step_s: 5.0
  times_s: [75.2, 150.4, 261.0]
