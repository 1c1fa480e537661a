# Trade study: launch latitude x target inclination for the baseline MAV ascent (trajopt run per
# case; 13 x 7 = 91 cases). `trajopt sweep scenarios/sweeps/mav_latitude_inclination.yaml`, then
# `scripts/plot sweep results/mav_latitude_inclination/cases.csv --x launch.latitude_deg
#  --y target.inclination_deg --z GLOM_kg --out FILE.png`.
sweep:
  scenario: ../mav_baseline.yaml
  command: run
  set:
    # The baseline's launch-azimuth bounds (30-70 deg) surround the 49 deg that 45 deg needs from
    # 21 deg N; this trade needs every azimuth from north (due north, i = 90) to east (i = |lat|).
    ascent_parameters.psi_T1.lower: 0
    ascent_parameters.psi_T1.upper: 90
  axes:
    - key: launch.latitude_deg
      range: [-30, 30, 5]
    - key: target.inclination_deg
      range: [30, 60, 5]
  summary_keys: [GLOM_kg, feasible, final_inclination_deg, constraint_violation, cpu_s]
  case_timeout_s: 600
  threads_per_case: 1
  slurm:
    cases_per_task: 4
    throttle: 16
