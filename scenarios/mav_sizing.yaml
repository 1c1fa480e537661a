# The baseline MAV with stage sizing: each stage's inert mass grows with the propellant it loads,
# inert = a + b * propellant, so the stage burn times t_1, t_2 trade one stage's mass against the
# other's and the optimum split is interior (with the baseline's fixed inert masses a shorter first
# stage always saves mass, and t_1 sits on its lower bound).
#
# Coefficients (pressure-fed MON-25/MMH stages of the Trinidad et al. 2012 baseline MAV):
#   b = 0.2 kg of tanks, pressurant and structure per kg of propellant for both stages, a typical
#       ratio of small pressure-fed bipropellant stages;
#   a = the fixed part (engine, thrust vector control, avionics; stage 2 also the attitude
#       control thrusters), chosen so that at the baseline optimum's propellant loads (65.8 kg and
#       25.4 kg) the inert masses are the baseline's 25 kg and 20 kg: a_1 = 12 kg, a_2 = 15 kg.
# The insertion reserve is stage-2 propellant too: it counts in stage 2's loaded propellant.
name: mav_sizing
kind: ascent
include:
  - mav_baseline.yaml

vehicle:
  stages:
    - name: stage1
      inert_kg: 12.0
      inert_per_propellant: 0.2
      thrust_n: 5300.0
      isp_s: 328.6
    - name: stage2
      inert_kg: 15.0
      inert_per_propellant: 0.2
      thrust_n: 2700.0
      isp_s: 328.6

ascent_parameters:
  t_1: {value: 40.0, lower: 10.0, upper: 100.0, active: true}   # stage-1 burn time [s]: free
