# kepler (docs/model.md §9): unperturbed two-body orbit about Mars (no J2, no drag, no thrust), one period.
# The 100-period variant is kepler_100.yaml (or --set propagation.kepler.periods=100).
name: kepler
kind: kepler
include:
  - ../../configs/mars.yaml
  - ../../configs/integrators/rkf78.yaml
propagation:
  kepler:
    periapsis_altitude_m: 460.0e3
    apoapsis_altitude_m: 580.0e3
    inclination_deg: 45.0
    raan_deg: 0.0
    arg_periapsis_deg: 0.0
    true_anomaly_deg: 0.0
    periods: 1
integrator:
  tolerance: 1.0e-13
output:
  sample_step_s: 10.0
