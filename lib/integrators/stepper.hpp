#pragma once
// Types shared by every integrator (RK family and TSI) and the event-aware propagation driver.
//
// A Stepper<Sys> (RK4, embedded RK pairs, TSI) provides:
//   using State = Eigen::Matrix<double, Sys::N, 1>;
//   void reset(double t0, const State& x0, double h0);      before a propagation / after an event
//   StepStatus step(const Sys&, const typename Sys::Mode&, double t, const State& x,
//                   double h_max, double& h_taken, State& x_new);
//       advances by 0 < h_taken ≤ h_max (adaptive steppers pick h from their controller and
//       never exceed h_max; RK4 takes min(step_s, h_max)); rejected attempts are retried inside.
//   void dense(double t, State& x) const;   state at t ∈ [t0, t0+h_taken] of the last step
//   StepStatus state_at(const Sys&, const typename Sys::Mode&, double t, State& x);
//       the state at t inside the last step with the method's full accuracy (RK: one step of
//       size t − t0 from the step start; TSI: the Taylor polynomial) — used to land on events
//   const IntegratorCounters& counters() const;
#include <cstdint>
#include <string_view>

namespace trajopt::integrators {

enum class StepStatus {
  ok,
  step_underflow,  // the controller asked for a step below min_step_s
  non_finite,      // NaN/Inf in the state or the right-hand side
  max_steps,       // step budget exhausted
};

std::string_view to_string(StepStatus s);

struct IntegratorCounters {
  std::int64_t steps = 0;            // accepted steps
  std::int64_t rejected_steps = 0;
  std::int64_t rhs_evaluations = 0;  // RK: RHS calls; TSI: Taylor-coefficient evaluations
  // Of the propagation driver's result only: RHS calls made for output samples alone, not
  // counted in rhs_evaluations (the solution is the same whatever the output grid).
  std::int64_t output_rhs_evaluations = 0;
  void clear() { *this = {}; }
};

// Step-size control shared by the adaptive methods. Error test per component:
//   |e_i| ≤ atol_i + rtol·max(|x_i|, |x_new_i|)
struct ToleranceSettings {
  double rtol = 1e-10;
  double atol_position_m = 1e-6;
  double atol_velocity_mps = 1e-9;
  double atol_mass_kg = 1e-9;
  double atol_other = 1e-12;  // components outside the r/v/m blocks
};

struct StepControl {
  double initial_step_s = 1.0;
  double min_step_s = 1e-12;
  double max_step_s = 1e6;
  double safety = 0.9;
  double max_growth = 5.0;
  double min_shrink = 0.2;
  std::int64_t max_steps = 10'000'000;
};

}  // namespace trajopt::integrators
