# A small, fast sweep for the tests: one propagation of the baseline's nominal ascent per case,
# launch latitude x launch azimuth (2 x 3 = 6 cases).
sweep:
  scenario: ../mav_baseline.yaml
  command: propagate
  axes:
    - key: launch.latitude_deg
      values: [0, 21]
    - key: ascent_parameters.psi_T1.value
      range: [40, 60, 10]
  summary_keys: [feasible, GLOM_kg, final_inclination_deg, insertion]
  case_timeout_s: 120
  slurm:
    cases_per_task: 2
    throttle: 2
