#pragma once
// Hermite–Simpson collocation in separated form (docs/formulation.md §11): on an interval of
// length h with node states x_a, x_b, midpoint state x_m and f = f(t, x, u) at the three points,
//   Hermite:  x_m − (x_a + x_b)/2 − h/8 (f_a − f_b) = 0
//   Simpson:  x_b − x_a − h/6 (f_a + 4 f_m + f_b) = 0.
// Together they make the cubic through (x_a, f_a), (x_b, f_b) pass through x_m with slope f_m:
// the state is that cubic, the control the quadratic through u_a, u_m, u_b.
#include <vector>

#include "collocation/dynamics.hpp"

namespace trajopt::collocation {

// f and ∂f/∂(x, u, t) at one collocation point.
struct PointEvaluation {
  std::vector<double> f, jac;
};

// The 2n defects of one interval (Hermite rows, then Simpson rows).
void interval_defects(int n, double h, const double* xa, const double* xm, const double* xb, const double* fa,
                      const double* fm, const double* fb, double* out);

// Their Jacobian, dense 2n × (3(n + nu) + 2), row-major, columns
//   [x_a, u_a, x_m, u_m, x_b, u_b, t_start, t_end]
// for an interval [τ_a, τ_b] of a phase from t_start to t_end: h = (τ_b − τ_a)(t_end − t_start)
// and a point at τ sits at t_start + τ (t_end − t_start).
void interval_jacobian(int n, int nu, double tau_a, double tau_b, double duration, const PointEvaluation& a,
                       const PointEvaluation& m, const PointEvaluation& b, double* out);

// The cubic state and its slope at s ∈ [0, 1] of an interval of length h.
void hermite_state(int n, double s, double h, const double* xa, const double* fa, const double* xb, const double* fb,
                   double* x, double* xdot);
// The quadratic control through u_a (s = 0), u_m (½), u_b (1).
void quadratic_control(int nu, double s, const double* ua, const double* um, const double* ub, double* u);

// Relative local error of the interval: the residual r = ẋ_c − f(t, x_c, u_c) of the cubic and
// quadratic interpolants (0 at the three collocation points) integrated by Simpson's rule over
// the quarter points, h/3 (|r(¼)| + |r(¾)|), per component divided by 1 + weight_i, the largest.
double interval_error(const PhaseDynamics& dyn, double t_a, double h, const double* xa, const double* ua,
                      const double* xm, const double* um, const double* xb, const double* ub, const double* fa,
                      const double* fb, const std::vector<double>& weight);

}  // namespace trajopt::collocation
