#pragma once
// One classical fourth-order Runge–Kutta step (core/rk4.hpp) on a hybrid system's mode, for the
// places that need a single step outside a stepper: the TSI start-up step where no Taylor series exists
// (taylor/taylor_stepper.hpp) and the hops of the RK event location (rk/event_predictor.hpp).
// rk::FixedStepper<Sys, RK4> integrates with the same method from its tableau (rk/tableaus.hpp),
// in the stage engine's summation order.
#include <Eigen/Core>

#include "core/rk4.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::rk {

// x(t + h) ≈ out from (t, x) with k1 = f(t, x) given: three RHS calls, into k2, k3, k4 (y is
// scratch). out = x + h/6·(k1 + 2k2 + 2k3 + k4).
template <ode::HybridSystem Sys, class State>
void classical_rk4(const Sys& sys, const typename Sys::Mode& m, double t, const State& x, double h,
                   const State& k1, State& k2, State& k3, State& k4, State& y, State& out) {
  core::classical_rk4_step([&](double s, const double* z, double* f) { sys.rhs(s, z, f, m); }, t, x, h, k1, k2, k3, k4, y, out);
}

}  // namespace trajopt::integrators::rk
