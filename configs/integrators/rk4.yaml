# Classical fixed-step Runge-Kutta 4.
integrator:
  method: rk4
  step_s: 0.1
