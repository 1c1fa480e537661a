# The lunar ascent of lunar_ascent.yaml as a payload problem (program mode, design.objective
# max_payload): the lift-off mass is fixed at 4700 kg and `trajopt run` maximises the payload
# that the stage, sized by the propellant it burns, leaves of it (docs/formulation.md §8).
#
# Stage sizing (inert = a + b × propellant, vehicle.stages.1.inert_kg / inert_per_propellant):
#   a = 1700 kg, the fixed part of an Apollo LM ascent stage class vehicle (cabin, engine,
#   structure, crew provisions; the LM's dry ascent stage was about 2150 kg with its 2350 kg
#   propellant tanks and pressurisation, Apollo 11 Press Kit (1969));
#   b = 0.1 kg per kg of propellant: tanks, helium pressurisation and their mounts of a
#   pressure-fed storable stage scale with the load (with a + b·2350 ≈ 1935 kg of inert mass at
#   the full LM load, about the LM's structure without its crew and cargo).
#   The stage loads exactly what its burn uses (no propellant_kg): the payload is
#   4700 − 1700 − 1.1 × propellant.
# Everything else (body, launch, engine, steering, target) is lunar_ascent.yaml's. At a fixed
# lift-off mass and thrust the flight does not depend on how the mass is split between payload
# and stage, so the optimum burns what lunar_ascent's max_final_mass optimum burns.
name: lunar_payload
kind: ascent
include:
  - ../../configs/bodies/moon.yaml
  - ../../configs/integrators/rkf78.yaml

body:
  j2: 0.0

atmosphere:
  model: none

launch:
  latitude_deg: 0.67
  longitude_deg: 0.0
  altitude_m: 0.0

vehicle:
  initial_mass_kg: 4700.0
  stages:
    - name: ascent_stage
      inert_kg: 1700.0
      inert_per_propellant: 0.1
      thrust_n: 15600.0
      isp_s: 311.0

burns:
  - {stage: 1, start_s: 0.0, duration_s: 420.0}   # design variable t_burn (its start value)

guidance:
  phases:
    - {name: vertical_rise, until_s: 10.0, steering: vertical}
    - {name: ascent, steering: linear_tangent, tan_a: 0.8, tan_b_per_s: -0.0025, azimuth_deg: 90.0}

target:
  elements:
    semi_major_axis_m: {value: 1787400.0, tolerance: 100.0}
    eccentricity: {value: 0.019581515, tolerance: 1.0e-5}   # (85 − 15) km / (2 a)

design:
  objective: max_payload
  variables:
    - {name: t_burn, bind: burns.1.duration_s, lower: 300.0, upper: 460.0, scale: 10.0}
    - {name: tan_a, bind: guidance.phases.2.tan_a, lower: -3.0, upper: 5.0, scale: 0.1}
    - {name: tan_b, bind: guidance.phases.2.tan_b_per_s, lower: -0.05, upper: 0.05, scale: 0.001}

propagation:
  stop_at: cutoff

optimiser:
  hops: 100
  stop: 20
  max_wall_s: 60

output:
  sample_step_s: 5.0
