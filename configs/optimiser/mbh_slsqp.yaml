# Monotonic basin hopping around NLopt SLSQP (SPEC §6).
optimiser:
  local: slsqp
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
  constraint_tolerance: 1.0e-6
  local_max_evaluations: 500
  gradient: forward
