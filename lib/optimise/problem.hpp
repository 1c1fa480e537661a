#pragma once
// A constrained nonlinear program, pagmo-style: a problem is a small class that knows its
// bounds and how to evaluate a point; algorithms (local solvers, MBH) only see this interface.
//
//   minimise f(x)  subject to  h(x) = 0 (n_eq),  g(x) <= 0 (n_ineq),  lower <= x <= upper.
//
// Feasibility and the feasibility-first comparison live here, in one place, so that every
// solver and MBH rank candidates identically.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace trajopt::optimise {

// The outcome of one evaluation. When the evaluation failed (e.g. the propagation behind it
// did not complete), `ok` is false, `reason` says why, and the values are finite penalties
// chosen by the problem: solvers keep running, and ranking puts failures last (see assess()).
struct Evaluation {
  double objective = 0.0;
  std::vector<double> eq;    // h(x), n_eq values, feasible when |h_i| <= tolerance
  std::vector<double> ineq;  // g(x), n_ineq values, feasible when g_j <= tolerance
  bool ok = true;
  std::string reason;        // empty when ok

  static Evaluation failure(std::string why, double penalty_objective, std::size_t n_eq,
                            std::size_t n_ineq, double penalty_constraint = 1.0) {
    Evaluation e;
    e.objective = penalty_objective;
    e.eq.assign(n_eq, penalty_constraint);
    e.ineq.assign(n_ineq, penalty_constraint);
    e.ok = false;
    e.reason = std::move(why);
    return e;
  }
};

// First derivatives. `jacobian` is row-major, (n_eq + n_ineq) rows × dimension columns,
// equality rows first, then inequality rows (the order of Evaluation::eq then ::ineq).
struct Gradient {
  std::vector<double> objective;
  std::vector<double> jacobian;
};

class Problem {
 public:
  virtual ~Problem() = default;

  virtual std::size_t dimension() const = 0;
  virtual std::size_t n_eq() const { return 0; }
  virtual std::size_t n_ineq() const { return 0; }
  std::size_t n_constraints() const { return n_eq() + n_ineq(); }

  // Box bounds, each of size dimension(). MBH needs finite bounds (it samples in them); the
  // local solvers accept ±infinity.
  virtual std::vector<double> lower() const = 0;
  virtual std::vector<double> upper() const = 0;

  // Typical magnitude of each variable (> 0). Sets finite-difference steps and the scaling of
  // unbounded variables. Default 1.
  virtual std::vector<double> scale() const { return std::vector<double>(dimension(), 1.0); }

  // Must not throw. Must be safe to call concurrently from several threads unless clone()
  // returns a copy (then each MBH chain evaluates its own copy).
  virtual Evaluation evaluate(const double* x) const = 0;

  // Optional analytic (or automatic) first derivatives. Returns false if unavailable or the
  // evaluation failed; callers then fall back to finite differences (gradients.hpp).
  virtual bool has_gradient() const { return false; }
  virtual bool gradient(const double* /*x*/, Gradient& /*out*/) const { return false; }

  // A private copy for a worker thread, or nullptr when evaluate() is already thread-safe.
  virtual std::unique_ptr<Problem> clone() const { return nullptr; }

  virtual std::string name() const { return "problem"; }
};

// ---- feasibility and ranking -------------------------------------------------------------

// Constraint violation: the largest single violation (infinity norm), so that one tolerance
// means "every constraint within tolerance": max(max_i |h_i|, max_j max(g_j, 0)).
inline double constraint_violation(const Evaluation& e) {
  double v = 0.0;
  for (double h : e.eq) v = std::max(v, std::fabs(h));
  for (double g : e.ineq) v = std::max(v, g);
  if (std::isnan(v)) return HUGE_VAL;
  for (double h : e.eq)
    if (std::isnan(h)) return HUGE_VAL;
  for (double g : e.ineq)
    if (std::isnan(g)) return HUGE_VAL;
  return v;
}

// What a comparison needs to know about a candidate.
struct Assessment {
  double objective = HUGE_VAL;
  double violation = HUGE_VAL;
  bool feasible = false;
  bool failed = true;  // the evaluation failed or produced NaN: ranks after everything else
};

inline Assessment assess(const Evaluation& e, double constraint_tolerance) {
  Assessment a;
  a.objective = e.objective;
  a.violation = constraint_violation(e);
  a.failed = !e.ok || std::isnan(e.objective);
  if (std::isnan(a.objective)) a.objective = HUGE_VAL;
  a.feasible = !a.failed && a.violation <= constraint_tolerance;
  return a;
}

// Feasibility-first ("Deb's rules"): a strictly better than b?
//   not failed beats failed; feasible beats infeasible; both feasible → lower objective;
//   both infeasible → lower violation (objective breaks an exact tie).
inline bool better(const Assessment& a, const Assessment& b) {
  if (a.failed != b.failed) return !a.failed;
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.objective < b.objective;
  if (a.violation != b.violation) return a.violation < b.violation;
  return a.objective < b.objective;
}

// a better than b by more than a relative margin (used by MBH to decide whether a hop counts
// as an improvement: re-finding the same minimum with 1e-13 less objective must not reset
// the funnel counter). A change in class (failed/feasible) is always significant.
inline bool significantly_better(const Assessment& a, const Assessment& b, double rel_margin) {
  if (!better(a, b)) return false;
  if (a.failed != b.failed || a.feasible != b.feasible) return true;
  if (a.feasible)
    return b.objective - a.objective > rel_margin * std::max(1.0, std::fabs(b.objective));
  return b.violation - a.violation > rel_margin * std::max(1.0, std::fabs(b.violation)) ||
         (a.violation == b.violation &&
          b.objective - a.objective > rel_margin * std::max(1.0, std::fabs(b.objective)));
}

}  // namespace trajopt::optimise
