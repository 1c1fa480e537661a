#include "optimise/nlopt_slsqp.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <exception>
#include <new>
#include <stdexcept>

namespace trajopt::optimise {
namespace {

struct Context {
  detail::TrackedProblem* tracked;
  LocalStatus stop_reason = LocalStatus::success;
};

// NLopt turns an nlopt::forced_stop thrown from a callback into a forced stop of the run.
void check_limits(Context& c) {
  const LocalStatus s = c.tracked->limit();
  if (s != LocalStatus::success) {
    c.stop_reason = s;
    throw nlopt::forced_stop();
  }
}

double objective(unsigned n, const double* u, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  check_limits(c);
  const Evaluation& e = c.tracked->at(u);
  if (grad) {
    const Gradient& g = c.tracked->gradient_at(u);
    std::copy(g.objective.begin(), g.objective.begin() + n, grad);
  }
  return e.objective;
}

// Equality rows come first in the Jacobian, inequality rows after them.
template <bool Equality>
void constraints(unsigned m, double* result, unsigned n, const double* u, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  check_limits(c);
  const Evaluation& e = c.tracked->at(u);
  const std::vector<double>& v = Equality ? e.eq : e.ineq;
  std::copy(v.begin(), v.begin() + m, result);
  if (grad) {
    const Gradient& g = c.tracked->gradient_at(u);
    const std::size_t first_row = Equality ? 0 : c.tracked->problem().n_eq();
    std::copy(g.jacobian.begin() + first_row * n, g.jacobian.begin() + (first_row + m) * n, grad);
  }
}

const char* nlopt_code(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_FAILURE";
  }
}

}  // namespace

LocalResult NloptSlsqp::solve(const Problem& problem, std::vector<double> x0, const SolveControl& control) const {
  detail::TrackedProblem tracked(problem, options_, control);
  const detail::VariableScaling& sc = tracked.scaling();
  const std::size_t n = problem.dimension();
  std::vector<double> u(n), lu(n), uu(n);
  if (x0.size() != n) {
    LocalResult r;
    r.x = std::move(x0);
    r.status = LocalStatus::failure;
    r.message = "x0 has the wrong dimension";
    return r;
  }
  {
    const std::vector<double> lb = problem.lower(), ub = problem.upper();
    for (std::size_t i = 0; i < n; ++i) x0[i] = std::clamp(x0[i], lb[i], ub[i]);
  }
  sc.to_u(x0.data(), u.data());
  for (std::size_t i = 0; i < n; ++i) {
    lu[i] = sc.u_lower(i);
    uu[i] = sc.u_upper(i);
    u[i] = std::clamp(u[i], lu[i], uu[i]);
  }

  Context ctx{&tracked};
  LocalStatus status = LocalStatus::failure;
  std::string message;
  try {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
    opt.set_lower_bounds(lu);
    opt.set_upper_bounds(uu);
    opt.set_min_objective(objective, &ctx);
    if (problem.n_eq() > 0)
      opt.add_equality_mconstraint(constraints<true>, &ctx,
                                   std::vector<double>(problem.n_eq(), options_.constraint_tolerance));
    if (problem.n_ineq() > 0)
      opt.add_inequality_mconstraint(constraints<false>, &ctx,
                                     std::vector<double>(problem.n_ineq(), options_.constraint_tolerance));
    opt.set_xtol_rel(options_.xtol_rel);
    // u is O(1) per variable, so a relative tolerance is also the right absolute one; without
    // it xtol_rel never triggers for a variable converging to its lower bound (u → 0).
    opt.set_xtol_abs(options_.xtol_rel);
    opt.set_ftol_rel(options_.ftol_rel);
    opt.set_maxeval(options_.max_iterations);
    double f = 0.0;
    const nlopt::result r = opt.optimize(u, f);
    message = nlopt_code(r);
    status = r == nlopt::MAXEVAL_REACHED ? LocalStatus::iteration_limit
           : r == nlopt::MAXTIME_REACHED ? LocalStatus::time_limit
                                         : LocalStatus::success;
  } catch (const nlopt::roundoff_limited& e) {
    status = LocalStatus::roundoff_limited;
    message = e.what();
  } catch (const nlopt::forced_stop& e) {
    status = ctx.stop_reason != LocalStatus::success ? ctx.stop_reason : LocalStatus::interrupted;
    message = e.what();
  } catch (const std::bad_alloc&) {
    status = LocalStatus::failure;
    message = "out of memory in NLopt";
  } catch (const std::exception& e) {
    // nlopt::opt throws std::runtime_error for NLOPT_FAILURE and std::invalid_argument for
    // NLOPT_INVALID_ARGS (e.g. SLSQP rejecting a singular least-squares subproblem).
    status = LocalStatus::failure;
    message = std::string("NLopt failure: ") + e.what();
  }
  return tracked.finish(u, status, message);
}

}  // namespace trajopt::optimise
