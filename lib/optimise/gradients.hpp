#pragma once
// First derivatives for the local solvers: finite differences (forward, central) with a step
// per variable from its scale, never stepping outside the bounds, and a check mode that
// compares finite differences with a problem's own derivatives. compute_gradient() is the one
// entry point the solvers call; exact derivatives (Taylor/dual machinery) plug in through
// Problem::has_gradient()/gradient() without touching the solvers.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "optimise/problem.hpp"

namespace trajopt::optimise {

enum class FdScheme { forward, central };

enum class GradientMode {
  automatic,  // the problem's gradient() when has_gradient(), else forward differences
  analytic,   // the problem's gradient(); forward differences if it declines
  forward,    // forward differences even if the problem has derivatives
  central,    // central differences
};

struct GradientStatus {
  std::size_t evaluations = 0;  // problem evaluations spent (0 for analytic)
  bool ok = true;               // false: some column could not be computed (set to 0)
  bool analytic = false;        // the problem's own derivatives were used
  std::string reason;           // first failed perturbed evaluation (may have been recovered)
};

// Step sizes of Gill, Murray & Wright (Practical Optimization, §8.6): truncation and
// round-off balance at h ~ sqrt(eps)·|x| for forward and cbrt(eps)·|x| for central
// differences; the scale keeps the step finite near x = 0.
inline double fd_step(double x, double scale, FdScheme scheme) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double factor = scheme == FdScheme::forward ? std::sqrt(eps) : std::cbrt(eps);
  return factor * std::max(std::fabs(x), scale);
}

namespace detail {

// objective, eq..., ineq... in one flat vector
inline void flatten(const Evaluation& e, std::vector<double>& out) {
  out.clear();
  out.push_back(e.objective);
  out.insert(out.end(), e.eq.begin(), e.eq.end());
  out.insert(out.end(), e.ineq.begin(), e.ineq.end());
}

inline void store_column(Gradient& g, std::size_t n, std::size_t i, const std::vector<double>& d) {
  g.objective[i] = d[0];
  for (std::size_t r = 1; r < d.size(); ++r) g.jacobian[(r - 1) * n + i] = d[r];
}

// Evaluates at x with x[i] = xi (restored afterwards); false if the evaluation failed.
inline bool eval_at(const Problem& p, std::vector<double>& x, std::size_t i, double xi,
                    std::vector<double>& values, GradientStatus& st) {
  const double saved = x[i];
  x[i] = xi;
  Evaluation e = p.evaluate(x.data());
  x[i] = saved;
  ++st.evaluations;
  if (!e.ok || std::isnan(e.objective)) {
    if (st.reason.empty()) st.reason = e.reason.empty() ? "NaN objective" : e.reason;
    return false;
  }
  flatten(e, values);
  return true;
}

}  // namespace detail

// Finite-difference gradient of objective and constraints at x. `f0` is the evaluation at x
// (already known to every caller). Steps go inward at a bound: forward differences become
// backward ones; central differences become the one-sided second-order formula
// f' ≈ (−3f(x) + 4f(x+h) − f(x+2h)) / 2h, which keeps O(h²) accuracy.
// A failed perturbed evaluation is retried on the other side; if that fails too the column
// is set to 0 and the status says so (the solver may then stop on a bad direction, which the
// caller's own re-check catches).
inline GradientStatus finite_difference_gradient(const Problem& p, const double* x_in,
                                                 const Evaluation& f0, FdScheme scheme,
                                                 Gradient& out) {
  const std::size_t n = p.dimension();
  const std::size_t m = p.n_constraints();
  const std::vector<double> lb = p.lower(), ub = p.upper(), sc = p.scale();
  out.objective.assign(n, 0.0);
  out.jacobian.assign(m * n, 0.0);
  GradientStatus st;
  std::vector<double> x(x_in, x_in + n), v0, v1, v2, d(m + 1, 0.0);
  detail::flatten(f0, v0);

  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i];
    const double room_up = ub[i] - xi, room_down = xi - lb[i];
    double h = fd_step(xi, sc[i], scheme);
    std::fill(d.begin(), d.end(), 0.0);

    // One-sided first-order difference in direction dir (±1), step limited by the room.
    auto one_sided = [&](double dir, double step) -> bool {
      const double room = dir > 0 ? room_up : room_down;
      if (room <= 0.0) return false;
      step = std::min(step, room);
      const double xp = xi + dir * step;
      const double hh = xp - xi;  // the step actually taken in floating point
      if (hh == 0.0 || !detail::eval_at(p, x, i, xp, v1, st)) return false;
      for (std::size_t r = 0; r <= m; ++r) d[r] = (v1[r] - v0[r]) / hh;
      return true;
    };

    bool done = false;
    if (scheme == FdScheme::forward) {
      const double dir = room_up >= h ? 1.0 : (room_down >= h ? -1.0 : (room_up >= room_down ? 1.0 : -1.0));
      done = one_sided(dir, h) || one_sided(-dir, h);
    } else if (room_up >= h && room_down >= h) {
      const double xp = xi + h, xm = xi - h;
      const bool okp = detail::eval_at(p, x, i, xp, v1, st);
      const bool okm = okp && detail::eval_at(p, x, i, xm, v2, st);
      if (okp && okm) {
        for (std::size_t r = 0; r <= m; ++r) d[r] = (v1[r] - v2[r]) / (xp - xm);
        done = true;
      } else {
        done = one_sided(okp ? 1.0 : -1.0, fd_step(xi, sc[i], FdScheme::forward));
      }
    } else {
      // Near a bound: second-order one-sided formula, inward.
      const double dir = room_up >= room_down ? 1.0 : -1.0;
      const double room = std::max(room_up, room_down);
      h = std::min(h, 0.5 * room);
      const double x1 = xi + dir * h, x2 = xi + 2.0 * dir * h;
      const double hh = x1 - xi;
      if (hh != 0.0 && detail::eval_at(p, x, i, x1, v1, st) && detail::eval_at(p, x, i, x2, v2, st)) {
        // (x2 − xi) may differ from 2·hh by rounding; the formula assumes equal spacing, and
        // the mismatch is O(eps·|x|/h) relative, below the truncation error.
        for (std::size_t r = 0; r <= m; ++r) d[r] = (-3.0 * v0[r] + 4.0 * v1[r] - v2[r]) / (2.0 * hh);
        done = true;
      } else {
        done = one_sided(dir, fd_step(xi, sc[i], FdScheme::forward));
      }
    }
    if (!done) {
      std::fill(d.begin(), d.end(), 0.0);
      st.ok = false;
    }
    detail::store_column(out, n, i, d);
  }
  return st;
}

// The gradient the solvers use, per `mode` (see GradientMode).
inline GradientStatus compute_gradient(const Problem& p, const double* x, const Evaluation& f0,
                                       GradientMode mode, Gradient& out) {
  const bool want_analytic =
      mode == GradientMode::analytic || (mode == GradientMode::automatic && p.has_gradient());
  if (want_analytic && p.gradient(x, out) && out.objective.size() == p.dimension() &&
      out.jacobian.size() == p.n_constraints() * p.dimension()) {
    GradientStatus st;
    st.analytic = true;
    return st;
  }
  return finite_difference_gradient(p, x, f0,
                                    mode == GradientMode::central ? FdScheme::central : FdScheme::forward,
                                    out);
}

// ---- check mode ------------------------------------------------------------------------

struct GradientCheck {
  bool available = false;        // the problem has derivatives and they were computed
  double max_rel_error = 0.0;    // max over all entries of |a − fd| / max(|a|, |fd|, floor)
  std::size_t worst_row = 0;     // 0 = objective, k = constraint k−1 (eq first, then ineq)
  std::size_t worst_variable = 0;
  double analytic_value = 0.0, fd_value = 0.0;  // at the worst entry
  // Per variable: the largest relative disagreement over all rows, and that row.
  std::vector<double> variable_rel_error;
  std::vector<std::size_t> variable_worst_row;
  std::size_t evaluations = 0;
  std::string message;
};

// Compares the problem's own derivatives with finite differences at x. `floor` keeps entries
// that are both ~0 from producing a meaningless relative error; `row_floor` does the same
// relative to the largest entry of each row (an entry 1e-6 of its row's scale is compared at
// that scale).
inline GradientCheck check_gradient(const Problem& p, const double* x, FdScheme scheme = FdScheme::central,
                                    double floor = 1e-8, double row_floor = 0.0) {
  GradientCheck c;
  const std::size_t n = p.dimension();
  const Evaluation f0 = p.evaluate(x);
  c.evaluations = 1;
  Gradient ga, gf;
  if (!p.has_gradient() || !p.gradient(x, ga)) {
    c.message = "problem provides no derivatives at this point";
    return c;
  }
  c.available = true;
  const GradientStatus st = finite_difference_gradient(p, x, f0, scheme, gf);
  c.evaluations += st.evaluations;
  c.variable_rel_error.assign(n, 0.0);
  c.variable_worst_row.assign(n, 0);
  double row_scale = 0.0;
  auto scale_of = [&](const double* a, const double* f) {
    row_scale = 0.0;
    for (std::size_t i = 0; i < n; ++i) row_scale = std::max({row_scale, std::fabs(a[i]), std::fabs(f[i])});
  };
  auto visit = [&](double a, double f, std::size_t row, std::size_t var) {
    double e = std::fabs(a - f) / std::max({std::fabs(a), std::fabs(f), floor, row_floor * row_scale});
    if (std::isnan(e)) e = HUGE_VAL;
    if (e > c.variable_rel_error[var]) {
      c.variable_rel_error[var] = e;
      c.variable_worst_row[var] = row;
    }
    if (e > c.max_rel_error) {
      c.max_rel_error = e;
      c.worst_row = row;
      c.worst_variable = var;
      c.analytic_value = a;
      c.fd_value = f;
    }
  };
  scale_of(ga.objective.data(), gf.objective.data());
  for (std::size_t i = 0; i < n; ++i) visit(ga.objective[i], gf.objective[i], 0, i);
  for (std::size_t r = 0; r < p.n_constraints(); ++r) {
    scale_of(ga.jacobian.data() + r * n, gf.jacobian.data() + r * n);
    for (std::size_t i = 0; i < n; ++i) visit(ga.jacobian[r * n + i], gf.jacobian[r * n + i], r + 1, i);
  }
  char rel[32];
  std::snprintf(rel, sizeof rel, "%.3g", c.max_rel_error);
  c.message = std::string("max relative disagreement ") + rel + " at row " +
              std::to_string(c.worst_row) + ", variable " + std::to_string(c.worst_variable) +
              (st.ok ? "" : " (some finite-difference evaluations failed: " + st.reason + ")");
  return c;
}

}  // namespace trajopt::optimise
