# Baseline lowest-GLOM MAV ascent (docs/formulation.md §6): Trinidad et al. 2012 two-stage liquid MAV
# (Petrovic-LS Table 3.9; docs/model.md §9) from Nili Fossae into a 460 x 580 km, 45 deg orbit.
# Twin: mav_baseline.ini (must resolve to the identical scenario).
name: mav_baseline
kind: ascent
include:
  - ../configs/mars.yaml
  - ../configs/atmosphere/mars_gram_2005_fit.yaml
  - ../configs/aerodynamics/mav_cd.yaml
  - ../configs/integrators/rkf78.yaml
  - ../configs/optimiser/mbh_slsqp.yaml

launch:                       # Nili Fossae (Petrovic-T §7.2.1), on the pad (V_G = 0) at t = 0
  latitude_deg: 21.0
  longitude_deg: 74.5
  altitude_m: -600.0          # MOLA

vehicle:
  payload_kg: 5.0             # sample container (Petrovic-LS Table 3.9)
  # ASSUMPTION (the sources give no stage masses): stage-1 inert 25 kg as in V2, stage-2
  # inert 20 kg. With the loaded propellant (burn times x mass flow + insertion reserve) this
  # gives a GLOM near the 227 kg of Trinidad et al. for burn times around 70 s + 70 s.
  stages:
    - name: stage1
      inert_kg: 25.0
      thrust_n: 5300.0
      isp_s: 328.6            # in the Martian atmosphere (Table 3.9)
    - name: stage2
      inert_kg: 20.0
      thrust_n: 2700.0
      isp_s: 328.6

# The 14 ascent parameters (Petrovic-LS §2.7, docs/formulation.md §1); a, e, i are left fixed at the
# target orbit (defaults). The nominal values are a feasible-ish start found by hand (coast
# apoapsis near 460 km, inclination near 45 deg); the bounds are the design space MBH samples:
# - eps_T1 at most 35 deg (the launch constraint; the problem also caps it there);
# - psi_T1 around the 49.2 deg launch heading that 45 deg needs from 21 deg N (Petrovic-LS eq. 6.9);
# - t_1 >= 40 s: with fixed inert masses a shorter first stage always saves GLOM (its 25 kg
#   inert mass is dropped earlier), so this bound is a design choice and is active at the optimum;
# - t_c1 long enough to coast up to near the stage-1 apoapsis, where stage 2 burns horizontally.
ascent_parameters:
  t_v:    {value: 3.0,   lower: 2.0,   upper: 10.0,  active: true}   # vertical rise [s]
  t_T1:   {value: 20.0,  lower: 5.0,   upper: 40.0,  active: true}   # first control phase [s]
  T_T1:   {value: 5300.0}                                             # full thrust, fixed
  eps_T1: {value: 35.0,  lower: 0.0,   upper: 35.0,  active: true}   # tilt from the vertical [deg]
  psi_T1: {value: 47.0,  lower: 30.0,  upper: 70.0,  active: true}   # azimuth from north [deg]
  t_1:    {value: 40.0,  lower: 40.0,  upper: 100.0, active: true}   # stage-1 burn time [s]
  t_c1:   {value: 500.0, lower: 100.0, upper: 800.0, active: true}   # coast after staging [s]
  t_2:    {value: 30.0,  lower: 10.0,  upper: 100.0, active: true}   # stage-2 burn time [s]
  t_T2:   {value: 0.0}                                                # no 2nd control phase
  eps_T2: {value: 0.0}
  T_T2:   {value: 2700.0}

target:
  periapsis_altitude_m: 460.0e3
  apoapsis_altitude_m: 580.0e3
  inclination_deg: 45.0
  inclination_tolerance_deg: 0.2
  max_launch_angle_from_vertical_deg: 35.0

propagation:
  stop_at: insertion          # coast to apoapsis, then the impulsive insertion burn
  max_time_s: 7200.0

optimiser:
  seed: 1

output:
  sample_step_s: 1.0
