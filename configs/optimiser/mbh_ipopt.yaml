# Monotonic basin hopping around Ipopt (limited-memory Hessian) (docs/formulation.md §4–§5).
optimiser:
  local: ipopt
  seed: 1
  hops: 100
  stop: 5
  perturb: 0.1           # fraction of (upper - lower) per active parameter
  perturbation: uniform
  chains: 2
  max_evaluations: 1000000
  max_wall_s: 50
  xtol_rel: 1.0e-8
  ftol_rel: 1.0e-10
  # Per constraint in its own unit (mission/ascent_problem.hpp): 1 m of coast apoapsis, 1 g of
  # insertion propellant, 0.001 deg of inclination. Tighter is below the propagation noise
  # (relative tolerance 1e-10 of ~4000 km is ~0.4 mm, amplified by the event location).
  constraint_tolerance: 1.0e-3
  local_max_evaluations: 500
  gradients: automatic
