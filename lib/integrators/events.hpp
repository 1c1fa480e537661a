#pragma once
// Root finding for event location (used by integrators/propagate.hpp; usable by TSI too).
//
// bracket_root() is the Illinois variant of regula falsi (Dowell & Jarratt 1971) on a bracket
// [ta, tb] with a sign change, plus two safeguards:
//   * every trial point is kept at least tol/2 inside the bracket, so that when the secant
//     estimate converges onto the root from one side the next trial falls on the other side
//     and the bracket itself — not just the estimate — shrinks below tol;
//   * a trial point that is not representable strictly inside the bracket ends the search
//     (tol below the spacing of doubles near t).
// The result keeps the sign convention of the input: f(ta) has the pre-crossing sign and
// f(tb) the post-crossing sign (or is exactly 0). The event driver lands on tb.
#include <algorithm>
#include <cmath>
#include <limits>

namespace trajopt::integrators::events {

struct RootBracket {
  double ta = 0.0, fa = 0.0;  // pre-crossing side
  double tb = 0.0, fb = 0.0;  // post-crossing side (fb has the new sign or is 0)
  int evaluations = 0;
  bool converged = false;     // tb − ta ≤ tol, or an exact zero was hit
  bool finite = true;         // false: f returned NaN/Inf inside the bracket
};

inline int sign_of(double g) { return (g > 0.0) - (g < 0.0); }

// f: callable double → double. Requires sign_of(fa) ≠ 0 and (fb == 0 or sign_of(fb) == −sign_of(fa)).
// `guess` (if strictly inside) is the first trial point. on_post(t) is called with every point
// that becomes the new tb (lets the caller keep the state computed there).
template <class F, class OnPost>
RootBracket bracket_root(F&& f, double ta, double fa, double tb, double fb, double tol,
                         double guess, OnPost&& on_post, int max_evaluations = 100) {
  RootBracket r{ta, fa, tb, fb, 0, false, true};
  if (fb == 0.0) {
    r.ta = tb;
    r.converged = true;
    return r;
  }
  const int sa = sign_of(fa);
  double ga = fa, gb = fb;  // Illinois-scaled copies used for the secant only
  int last_side = 0;        // −1: a moved last, +1: b moved last
  double t = (guess > ta && guess < tb) ? guess : (ta * gb - tb * ga) / (gb - ga);
  while (r.evaluations < max_evaluations) {
    if (r.tb - r.ta <= tol) {
      r.converged = true;
      return r;
    }
    const double lo = r.ta + 0.5 * tol, hi = r.tb - 0.5 * tol;
    if (!std::isfinite(t)) t = 0.5 * (r.ta + r.tb);
    t = lo > hi ? 0.5 * (r.ta + r.tb) : std::clamp(t, lo, hi);
    if (!(t > r.ta && t < r.tb)) {  // no representable interior point: as good as it gets
      r.converged = true;
      return r;
    }
    const double ft = f(t);
    ++r.evaluations;
    if (!std::isfinite(ft)) {
      r.finite = false;
      return r;
    }
    if (ft == 0.0) {
      r.ta = r.tb = t;
      r.fb = 0.0;
      on_post(t);
      r.converged = true;
      return r;
    }
    if (sign_of(ft) == sa) {
      r.ta = t;
      r.fa = ga = ft;
      if (last_side == -1) gb *= 0.5;
      last_side = -1;
    } else {
      r.tb = t;
      r.fb = gb = ft;
      on_post(t);
      if (last_side == +1) ga *= 0.5;
      last_side = +1;
    }
    t = (r.ta * gb - r.tb * ga) / (gb - ga);
  }
  r.converged = r.tb - r.ta <= tol;
  return r;
}

template <class F>
RootBracket bracket_root(F&& f, double ta, double fa, double tb, double fb, double tol,
                         double guess = -std::numeric_limits<double>::infinity()) {
  return bracket_root(static_cast<F&&>(f), ta, fa, tb, fb, tol, guess, [](double) {});
}

}  // namespace trajopt::integrators::events
