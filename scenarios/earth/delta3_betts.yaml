# Delta III launch of Betts (2010), Practical Methods for Optimal Control and Estimation Using
# Nonlinear Programming, 2nd ed., SIAM, Example 6.15: nine strap-on solids (six at lift-off,
# three at their burnout), a first stage burning 261 s, a second stage burning the rest.
#
# `trajopt run` OPTIMISES it in program mode (docs/formulation.md "Program mode"): maximum mass
# at the second-stage cutoff, the five target elements within the tolerances below, 17 design
# variables with a parametrised steering:
#   0-2 s vertical; 2-261 s elevation above the local horizontal piecewise linear through nodes
#   at 2, 25, 50, 75.2, 100, 125, 150.4, 200, 261 s and azimuth through nodes at 2, 130, 261 s
#   (12 variables); from 261 s the linear-tangent law tan(elevation) = a + b (t - 261 s) with an
#   azimuth linear in time (4 variables); the stage-2 burn time (1 variable).
# `trajopt propagate` flies the design variables' values (the start of the search) and shows the
# element-group bookkeeping (lift-off 301454 kg, casings dropped at 75.2 s and 150.4 s, stage-1
# dry mass at 261 s).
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
#   With the parametrised steering here, run finds about 7522 kg (docs/formulation.md §7).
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
  - {stage: 2, start_s: 261.0, duration_s: 663.14}   # design variable t2 below (its start value)

guidance:
  phases:
    - {name: vertical_rise, until_s: 2.0, steering: vertical}
    - name: boost
      until_s: 261.0
      steering: angles
      elevation_deg:         # a guess: linear from 88 deg at 2 s to 50, 30, 20 deg at 75.2, 150.4, 261 s
        t_s: [2.0, 25.0, 50.0, 75.2, 100.0, 125.0, 150.4, 200.0, 261.0]
        deg: [88.0, 76.1, 63.1, 50.0, 43.4, 36.8, 30.0, 25.5, 20.0]
      azimuth_deg: {t_s: [2.0, 130.0, 261.0], deg: [90.0, 90.0, 90.0]}
    - name: stage2
      steering: linear_tangent
      tan_a: 0.3
      tan_b_per_s: -0.001
      azimuth_deg: {t_s: [261.0, 924.0], deg: [90.0, 90.0]}

target:
  elements:
    semi_major_axis_m: {value: 24361140.0, tolerance: 100.0}
    eccentricity: {value: 0.7308, tolerance: 1.0e-5}
    inclination_deg: {value: 28.5, tolerance: 0.01}
    raan_deg: {value: 269.8, tolerance: 0.01}
    arg_periapsis_deg: {value: 130.5, tolerance: 0.01}

design:
  objective: max_final_mass
  variables:
    - {name: t2, bind: burns.2.duration_s, lower: 500.0, upper: 700.0, scale: 10.0}
    - {name: el_1, bind: guidance.phases.2.elevation_deg.deg.1, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_2, bind: guidance.phases.2.elevation_deg.deg.2, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_3, bind: guidance.phases.2.elevation_deg.deg.3, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_4, bind: guidance.phases.2.elevation_deg.deg.4, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_5, bind: guidance.phases.2.elevation_deg.deg.5, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_6, bind: guidance.phases.2.elevation_deg.deg.6, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_7, bind: guidance.phases.2.elevation_deg.deg.7, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_8, bind: guidance.phases.2.elevation_deg.deg.8, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: el_9, bind: guidance.phases.2.elevation_deg.deg.9, lower: -30.0, upper: 90.0, scale: 1.0}
    - {name: az_1, bind: guidance.phases.2.azimuth_deg.deg.1, lower: 60.0, upper: 120.0, scale: 1.0}
    - {name: az_2, bind: guidance.phases.2.azimuth_deg.deg.2, lower: 60.0, upper: 120.0, scale: 1.0}
    - {name: az_3, bind: guidance.phases.2.azimuth_deg.deg.3, lower: 60.0, upper: 120.0, scale: 1.0}
    - {name: tan_a, bind: guidance.phases.3.tan_a, lower: -2.0, upper: 2.0, scale: 0.1}
    - {name: tan_b, bind: guidance.phases.3.tan_b_per_s, lower: -0.02, upper: 0.02, scale: 0.001}
    - {name: az2_261, bind: guidance.phases.3.azimuth_deg.deg.1, lower: 60.0, upper: 120.0, scale: 1.0}
    - {name: az2_924, bind: guidance.phases.3.azimuth_deg.deg.2, lower: 60.0, upper: 120.0, scale: 1.0}

propagation:
  stop_at: cutoff

optimiser:                     # a few seconds on one core
  hops: 100
  stop: 5
  max_wall_s: 120
  # 1e-3 of each element's normalising unit (1 m in a, 1e-6 in e, 1e-4 deg in the angles) on
  # top of the target tolerances: with 1e-6 (1 mm) SLSQP on finite differences ends some seeds
  # 0.2 m outside a's 100 m band, reported infeasible.
  constraint_tolerance: 1.0e-3

output:
  sample_step_s: 5.0
  times_s: [75.2, 150.4, 261.0]
