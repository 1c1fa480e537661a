# kepler over 100 periods (same orbit as kepler.yaml).
name: kepler_100
include: kepler.yaml
propagation:
  kepler:
    periods: 100
output:
  sample_step_s: 600.0
