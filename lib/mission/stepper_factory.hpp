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

// The TSI settings the scenario exposes; the stepper's others keep TaylorOptions' defaults.
inline taylor::TaylorOptions taylor_options(const scenario::Integrator& c) {
  taylor::TaylorOptions o;
  o.order = c.order;  // 0 = auto
  o.rule = c.tsi_step_rule;
  o.step_check = c.tsi_step_check;
  o.compiled = c.tsi_compile;
  return o;
}

// The TSI order actually used (resolving `auto` from the tolerance).
inline int effective_tsi_order(const scenario::Integrator& c) {
  return c.order > 0 ? c.order : taylor::auto_order(c.rtol);
}

// Human-readable integrator label for summary.csv, e.g. "rkf78" or "tsi".
inline std::string method_name(const scenario::Integrator& c) { return std::string(scenario::to_string(c.method)); }

template <ode::HybridSystem Sys, class F>
decltype(auto) with_stepper(const scenario::Integrator& c, F&& f) {
  // The options are the steppers' ToleranceSettings and StepControl (integrators/stepper.hpp).
  const integrators::ToleranceSettings& tol = c;
  const integrators::StepControl& ctl = c;
  switch (c.method) {
    case scenario::Method::rk4: {
      integrators::rk::RK4Stepper<Sys> s(c.initial_step_s);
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
