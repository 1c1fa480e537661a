# Taylor series integration; order from the tolerance unless set (e.g. --set integrator.order=20).
integrator:
  method: tsi
  order: auto
  tolerance: 1.0e-10
  step_s: 0.2            # initial step (default of the Petrovic-T author's code)
  atol_position_m: 1.0e-6
  atol_velocity_mps: 1.0e-9
  atol_mass_kg: 1.0e-9
  tsi_step_rule: jorba_zou
  tsi_step_check: none   # or defect: a-posteriori check of every step (docs/model.md §14)
