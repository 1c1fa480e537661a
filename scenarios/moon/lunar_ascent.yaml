# One-stage ascent from the lunar surface into a 15 x 85 km lunar orbit, an Apollo Lunar Module
# ascent stage class vehicle (program mode: `trajopt run` maximises the mass at cutoff).
#
# Vehicle (Apollo LM ascent stage; NASA, Apollo 11 Press Kit (1969), "Lunar Module" and
# Apollo 11 Mission Report MSC-00171 (1969), §5 and Table 7-I; rounded):
#   lift-off mass 4700 kg, of which propellant 2350 kg (Aerozine 50 / N2O4),
#   ascent propulsion system: 15.6 kN (3500 lbf) constant thrust, Isp 311 s (vacuum).
#   The ideal Δv of the full load is g0 Isp ln(4700/2350) = 2114 m/s; Apollo 11's ascent to
#   about 17 x 83 km used about 1.85 km/s (burn 434 s), which leaves a reserve.
# Environment: configs/bodies/moon.yaml (DE430 GM, mean radius 1737.4 km, synchronous rotation)
#   without J2 (a 7-minute ascent), no atmosphere. Launch from Tranquility Base latitude 0.67 N
#   (longitude 0 here: the elements are in the frame whose x axis passes through the launch
#   meridian at lift-off), due east.
# Target: periapsis 15 km, apoapsis 85 km (a = R + 50 km, e = 35 km / a), equatorial-ish:
#   inclination 0.67 deg follows from a due-east launch and is not constrained.
# Steering: 10 s vertical rise, then the linear-tangent law tan θ = a + b (t − 10 s) in the local
#   horizontal frame, azimuth 90 deg; the cutoff time is the third design variable.
name: lunar_ascent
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
  payload_kg: 0.0
  stages:
    - name: ascent_stage
      inert_kg: 2350.0        # dry stage with crew and cargo: 4700 − 2350
      propellant_kg: 2350.0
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
  objective: max_final_mass
  variables:
    - {name: t_burn, bind: burns.1.duration_s, lower: 300.0, upper: 460.0, scale: 10.0}
    - {name: tan_a, bind: guidance.phases.2.tan_a, lower: -3.0, upper: 5.0, scale: 0.1}
    - {name: tan_b, bind: guidance.phases.2.tan_b_per_s, lower: -0.05, upper: 0.05, scale: 0.001}

propagation:
  stop_at: cutoff

optimiser:                     # well under a second on one core
  hops: 100
  stop: 20
  max_wall_s: 60

output:
  sample_step_s: 5.0
