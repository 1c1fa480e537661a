#pragma once
// The common interface of the local NLP solvers (NLopt SLSQP, Ipopt) that MBH drives.
//
// Every solver: scales the variables to O(1) from the bounds, counts every problem
// evaluation (including finite-difference ones), honours a cooperative stop flag, a deadline
// and an evaluation budget *inside* the solve, never lets an exception escape, and — whatever
// the library reports — re-evaluates its final point and judges feasibility itself. If the
// library ends on a point worse (feasibility-first) than one it visited, the visited one is
// returned.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "optimise/gradients.hpp"
#include "optimise/local_status.hpp"
#include "optimise/problem.hpp"

namespace trajopt::optimise {

struct LocalOptions {
  double constraint_tolerance = 1e-6;  // per constraint, in the constraint's units
  double xtol_rel = 1e-8;              // on the scaled variables (range [0,1] per bounded variable)
  double ftol_rel = 1e-10;             // NLopt relative objective change
  double optimality_tolerance = 1e-8;  // Ipopt `tol`
  int max_iterations = 500;            // NLopt maxeval (objective calls), Ipopt max_iter
  std::size_t max_evaluations = 100000;  // problem evaluations incl. finite differences
  // Gradients per solve (one per SQP iteration), however they are computed: with exact
  // gradients an iteration costs one evaluation, so max_evaluations alone would allow far more
  // iterations than with finite differences.
  std::size_t max_gradients = std::numeric_limits<std::size_t>::max();
  GradientMode gradient = GradientMode::automatic;
  int log_level = 0;                   // Ipopt journal level captured into LocalResult::log (0 none, 5 iterations)
};

// Per-call limits from the caller (MBH): stop flag, deadline, remaining evaluation budget.
struct SolveControl {
  const std::atomic<bool>* stop = nullptr;
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  std::size_t max_evaluations = std::numeric_limits<std::size_t>::max();
  // Seconds of wall time so far that do not count against the deadline (MbhOptions::uncounted_s).
  std::function<double()> uncounted_s;
  // The deadline, moved on by the uncounted time: whether it has passed.
  bool past_deadline() const {
    if (deadline == std::chrono::steady_clock::time_point::max()) return false;
    auto now = std::chrono::steady_clock::now();
    if (uncounted_s)
      now -= std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(uncounted_s()));
    return now >= deadline;
  }
};

struct LocalResult {
  std::vector<double> x;
  double objective = HUGE_VAL;
  double violation = HUGE_VAL;
  bool feasible = false;
  bool failed = true;            // the evaluation at x failed
  std::size_t evaluations = 0;   // all problem evaluations of this solve
  LocalStatus status = LocalStatus::failure;
  std::string message;           // library return code / exception text / failure reason
  std::string log;               // captured solver output (Ipopt journal), may be empty
  Assessment start;              // the first evaluation (at x0)

  Assessment assessment() const { return Assessment{objective, violation, feasible, failed}; }
};

class LocalSolver {
 public:
  virtual ~LocalSolver() = default;
  virtual LocalResult solve(const Problem& problem, std::vector<double> x0,
                            const SolveControl& control = {}) const = 0;
  virtual std::string name() const = 0;
};

namespace detail {

// Affine map between the problem's variables x and the solver's u:
//   finite bounds: x = lb + (ub − lb)·u, u ∈ [0, 1];  otherwise x = scale·u.
class VariableScaling {
 public:
  explicit VariableScaling(const Problem& p) : lb_(p.lower()), ub_(p.upper()), sc_(p.scale()) {
    const std::size_t n = lb_.size();
    offset_.assign(n, 0.0);
    factor_.assign(n, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(lb_[i]) && std::isfinite(ub_[i]) && ub_[i] > lb_[i]) {
        offset_[i] = lb_[i];
        factor_[i] = ub_[i] - lb_[i];
      } else {
        factor_[i] = sc_[i] > 0.0 ? sc_[i] : 1.0;
      }
    }
  }
  std::size_t size() const { return lb_.size(); }
  // x from u, clipped to the original bounds (the map's rounding must not leave them)
  void to_x(const double* u, double* x) const {
    for (std::size_t i = 0; i < size(); ++i)
      x[i] = std::clamp(offset_[i] + factor_[i] * u[i], lb_[i], ub_[i]);
  }
  void to_u(const double* x, double* u) const {
    for (std::size_t i = 0; i < size(); ++i) u[i] = (x[i] - offset_[i]) / factor_[i];
  }
  double u_lower(std::size_t i) const { return std::isfinite(lb_[i]) ? (lb_[i] - offset_[i]) / factor_[i] : -HUGE_VAL; }
  double u_upper(std::size_t i) const { return std::isfinite(ub_[i]) ? (ub_[i] - offset_[i]) / factor_[i] : HUGE_VAL; }
  double factor(std::size_t i) const { return factor_[i]; }

 private:
  std::vector<double> lb_, ub_, sc_, offset_, factor_;
};

// What both solver adapters share: evaluation in scaled variables with a one-point cache,
// gradients by compute_gradient() with the chain rule, counting, limits, best-visited point.
class TrackedProblem {
 public:
  TrackedProblem(const Problem& p, const LocalOptions& o, const SolveControl& c)
      : p_(p), opt_(o), ctl_(c), scaling_(p), x_(p.dimension()) {}

  const Problem& problem() const { return p_; }
  const VariableScaling& scaling() const { return scaling_; }
  std::size_t evaluations() const { return evaluations_; }

  // Evaluation at scaled point u (cached: the solvers ask for f and c at the same point).
  const Evaluation& at(const double* u) {
    if (!have_eval_ || !same_u(u)) {
      cache_u_.assign(u, u + scaling_.size());
      scaling_.to_x(u, x_.data());
      eval_ = p_.evaluate(x_.data());
      ++evaluations_;
      have_eval_ = true;
      have_grad_ = false;
      const Assessment a = assess(eval_, opt_.constraint_tolerance);
      if (evaluations_ == 1) first_ = a;
      if (!have_best_ || better(a, best_)) {
        best_ = a;
        best_x_ = x_;
        have_best_ = true;
      }
    }
    return eval_;
  }

  // Gradient with respect to u at u: objective (size n) and Jacobian (m × n row-major).
  const Gradient& gradient_at(const double* u) {
    at(u);
    if (!have_grad_) {
      const GradientStatus st = compute_gradient(p_, x_.data(), eval_, opt_.gradient, grad_);
      evaluations_ += st.evaluations;
      ++gradients_;
      const std::size_t n = scaling_.size(), m = p_.n_constraints();
      for (std::size_t i = 0; i < n; ++i) {
        const double f = scaling_.factor(i);
        grad_.objective[i] *= f;
        for (std::size_t r = 0; r < m; ++r) grad_.jacobian[r * n + i] *= f;
      }
      have_grad_ = true;
    }
    return grad_;
  }

  // A reason to stop now, or success when the solve may go on.
  LocalStatus limit() const {
    if (ctl_.stop && ctl_.stop->load(std::memory_order_relaxed)) return LocalStatus::interrupted;
    if (evaluations_ >= std::min(opt_.max_evaluations, ctl_.max_evaluations)) return LocalStatus::evaluation_limit;
    if (gradients_ >= opt_.max_gradients) return LocalStatus::iteration_limit;
    if (ctl_.past_deadline()) return LocalStatus::time_limit;
    return LocalStatus::success;
  }

  // The result: re-evaluate the library's final point ourselves (one evaluation), judge its
  // feasibility, and fall back to the best visited point if that is strictly better.
  LocalResult finish(const std::vector<double>& u_final, LocalStatus library_status, std::string message) {
    LocalResult r;
    r.x.resize(scaling_.size());
    scaling_.to_x(u_final.data(), r.x.data());
    Evaluation e = p_.evaluate(r.x.data());
    ++evaluations_;
    Assessment a = assess(e, opt_.constraint_tolerance);
    if (evaluations_ == 1) first_ = a;
    if (have_best_ && better(best_, a)) {
      r.x = best_x_;
      a = best_;
      message += "; returned the best visited point (better than the solver's final point)";
    }
    r.objective = a.objective;
    r.violation = a.violation;
    r.feasible = a.feasible;
    r.failed = a.failed;
    r.evaluations = evaluations_;
    r.start = first_;
    r.status = library_status;
    if (library_status == LocalStatus::success && !a.feasible) r.status = LocalStatus::infeasible;
    if (a.failed) {
      r.status = LocalStatus::evaluation_failed;
      message += "; evaluation failed: " + e.reason;
    }
    r.message = std::move(message);
    return r;
  }

 private:
  bool same_u(const double* u) const {
    for (std::size_t i = 0; i < cache_u_.size(); ++i)
      if (cache_u_[i] != u[i]) return false;
    return true;
  }

  const Problem& p_;
  LocalOptions opt_;
  SolveControl ctl_;
  VariableScaling scaling_;
  std::vector<double> x_, cache_u_, best_x_;
  Evaluation eval_;
  Gradient grad_;
  bool have_eval_ = false, have_grad_ = false, have_best_ = false;
  Assessment first_, best_;
  std::size_t evaluations_ = 0, gradients_ = 0;
};

}  // namespace detail
}  // namespace trajopt::optimise
