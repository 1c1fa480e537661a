#pragma once
// Runtime choice of the integrator (scenario `integrator.method`) for a compile-time system:
// with_stepper(settings, f) builds the configured stepper on the stack and calls f(stepper).
// The propagation driver is instantiated once per method; nothing is virtual in the step loop.
// TSI: the stepper borrows this thread's Taylor tape cache (taylor::thread_tape_cache<Sys>), so
// the modes' tapes are built once per thread and system content, not once per propagation.
#include <string>

#include "integrators/rk/steppers.hpp"
#include "integrators/stepper.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "ode/hybrid_system.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

inline integrators::ToleranceSettings tolerance_settings(const scenario::Integrator& c) {
  integrators::ToleranceSettings t;
  t.rtol = c.tolerance;
  t.atol_position_m = c.atol_position_m;
  t.atol_velocity_mps = c.atol_velocity_mps;
  t.atol_mass_kg = c.atol_mass_kg;
  t.atol_other = c.atol_other;
  return t;
}

inline integrators::StepControl step_control(const scenario::Integrator& c) {
  integrators::StepControl s;
  s.initial_step_s = c.step_s;
  s.min_step_s = c.min_step_s;
  s.max_step_s = c.max_step_s;
  s.safety = c.safety;
  s.max_growth = c.max_growth;
  s.min_shrink = c.min_shrink;
  s.max_steps = c.max_steps;
  return s;
}

inline taylor::TaylorOptions taylor_options(const scenario::Integrator& c) {
  taylor::TaylorOptions o;
  o.order = c.order;  // 0 = auto
  o.rule = c.tsi_step_rule == scenario::TsiStepRule::scott_martini ? taylor::StepSizeRule::scott_martini
                                                                    : taylor::StepSizeRule::jorba_zou;
  o.step_check = c.tsi_step_check == scenario::TsiStepCheck::defect ? taylor::StepCheck::defect : taylor::StepCheck::none;
  o.compiled = c.tsi_compile;
  return o;
}

// The TSI order actually used (resolving `auto` from the tolerance).
inline int effective_tsi_order(const scenario::Integrator& c) {
  return c.order > 0 ? c.order : taylor::auto_order(c.tolerance);
}

// Human-readable integrator label for summary.csv, e.g. "rkf78" or "tsi".
inline std::string method_name(const scenario::Integrator& c) { return std::string(scenario::to_string(c.method)); }

template <ode::HybridSystem Sys, class F>
decltype(auto) with_stepper(const scenario::Integrator& c, F&& f) {
  const auto tol = tolerance_settings(c);
  const auto ctl = step_control(c);
  switch (c.method) {
    case scenario::Method::rk4: {
      integrators::rk::RK4Stepper<Sys> s(c.step_s);
      return f(s);
    }
    case scenario::Method::rkf45: {
      integrators::rk::RKF45Stepper<Sys> s(tol, ctl);
      return f(s);
    }
    case scenario::Method::rkf78: {
      integrators::rk::RKF78Stepper<Sys> s(tol, ctl);
      return f(s);
    }
    case scenario::Method::dopri87: {
      integrators::rk::DOPRI87Stepper<Sys> s(tol, ctl);
      return f(s);
    }
    case scenario::Method::tsi:
    default: {
      // The tapes persist across propagations in this thread's cache (taylor_system.hpp:
      // re-used only when the re-recorded tape is identical, constants included).
      taylor::TaylorStepper<Sys> s(tol, ctl, taylor_options(c));
      const taylor::ThreadTapeLease<Sys> lease(s);
      return f(s);
    }
  }
}

}  // namespace trajopt::mission
