# GLOM of the sized MAV (scenarios/mav_sizing.yaml) with the stage-1 burn time t_1 held fixed at
# each value and everything else optimised: the curve's minimum is the interior t_1 that
# `trajopt run scenarios/mav_sizing.yaml` finds with t_1 free (docs/formulation.md, stage sizing).
sweep:
  scenario: ../mav_sizing.yaml
  command: run
  axes:
    - key: ascent_parameters.t_1.value
      values: [10, 12, 14, 16, 18, 20, 24, 28, 34, 40]
  set:
    ascent_parameters.t_1.active: false
  summary_keys: [status, feasible, GLOM_kg, constraint_violation]
  case_timeout_s: 600
