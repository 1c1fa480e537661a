#pragma once
// State-event prediction and location for the explicit RK steppers (rk/steppers.hpp provides it
// to the propagation driver as `event_predictor`; the driver's side: integrators/event_location.hpp).
//
// state_at() of an RK stepper costs a full re-step (stages − 1 RHS calls) per trial point; root
// finding on it alone took ~3–4 trials per event. Instead, Newton on the trajectory from an
// exact base point: the end of a step that ended near the crossing (predicted,
// crossing_after_step(); no RHS call for the base) or, for a step straddling a crossing farther
// inside, refine():
//   1. one exact re-step to the dense-output root τ1 (x1 = state_at(τ1), full accuracy);
//   2. f1 = f(τ1, x1) (one RHS call) and the slope of g_i along the trajectory,
//      ġ = (g(τ1+ε, x1+εf1) − g(τ1−ε, x1−εf1)) / 2ε (the O(ε²) position terms cancel);
//   3. Newton root τr = τ1 − g(τ1)/ġ, and the two points τr ± tol/4 reached from (τ1, x1) by
//      one explicit-midpoint step each (one RHS call; local error O(d³·x⁽³⁾), d = |τ − τ1|
//      ≤ 1e-5·h, far below the RK step's own error; an Euler step, no RHS call, for
//      d ≤ 1e-7·h); a longer correction (≤ hop_fraction·h) moves the base by an RK4 hop;
//   4. if g_i has the pre-crossing sign at τr − tol/4 and the post-crossing sign (or 0) at
//      τr + tol/4, the bracket (width tol/2) is verified and the driver lands on τr + tol/4;
//      otherwise Newton continues from the end point that failed (at most 3 rounds).
// About 12 + 3 RHS calls per event located from a re-step, ~0–5 from a step end, instead of ~40
// (docs/performance.md). Anything unusual (guess outside the step, flat or non-finite g,
// correction too large) returns 0 and the driver falls back to bracket_root() on state_at().
// Off (every call a no-op returning 0) unless PropagateOptions::newton_event_location.
//
// Needs of the stepper St: state_at(), last_start_slope(), last_end_slope() (f at both ends of
// the last step) and seed_slope(t, x, m, f) (a k1 hand-over after an event).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "integrators/events.hpp"
#include "integrators/propagation_state.hpp"
#include "integrators/propagation_types.hpp"
#include "integrators/rk/classical_rk4.hpp"
#include "integrators/stepper.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::rk {

template <ode::HybridSystem Sys, class St>
class EventPredictor {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  using Point = integrators::detail::PropagationPoint<Sys>;
  using G = typename Point::G;

  EventPredictor(const Sys& sys, St& st, const PropagateOptions& opt, const Point& p)
      : sys_(sys), st_(st), opt_(opt), p_(p) {}

  // The end of the next step: a crossing predicted before t_stop, else t_stop.
  double step_end(double t_stop) {
    pred_clip_ = t_pred_ > p_.t && t_pred_ < t_stop;
    const double t_lim = pred_clip_ ? t_pred_ : t_stop;
    t_pred_ = ode::never;
    return t_lim;
  }
  // The last step_end() was a predicted crossing.
  bool clipped() const { return pred_clip_; }

  // A state event fired: no prediction is pending.
  void forget() {
    t_pred_ = ode::never;
    t_slopes_ = std::nan("");
    pred_clips_ = 0;
  }

  // A step without crossing is about to be accepted (p_ is still its start).
  void before_accept() {
    w_.gp = p_.g0;
    w_.xp0 = p_.x;
  }

  // After accepting that step (p_ is its end): 1 with an event just ahead in (sw, te, xe, ge),
  // 0 nothing (perhaps a crossing predicted inside the next step), −1 a non-finite state.
  int after_plain_step(double t_prev, bool at_stop, double h_restart, int& sw, double& te, State& xe, G& ge) {
    if (!opt_.newton_event_location) return 0;
    return crossing_after_step(t_prev, at_stop, h_restart, sw, te, xe, ge);
  }

  // After an event at p_ (the new mode's signs set): see predict_after_event().
  void after_event(bool fresh, double h_restart) { predict_after_event(fresh, h_restart); }

  // Switch i changed sign in the step [p_.t, t1] (end state x1) with its dense root td and the
  // left bracket end ta: a root within the trusted hop length of the step end (a step that ended
  // at a predicted crossing and overshot it slightly) is located by Newton from the end point,
  // whose state and slope the step has computed anyway — no re-step. Result codes of refine().
  int refine_near_end(int i, double t1, const State& x1, double td, double ta, double& te, State& xe) {
    const double h = t1 - p_.t;
    if (!(opt_.newton_event_location && t1 - td <= hop_fraction * h)) return 0;
    return newton_from(i, t1, x1, st_.last_end_slope(), h, ta,
                       std::min(t1 + 2.0 * hop_fraction * h, std::min(p_.t_te, opt_.t_end)), te, xe);
  }

  // Switch i crosses in [ta, tb] of the last step near `guess`: one re-step there, then Newton.
  int refine(int i, double ta, double tb, double guess, double& te, State& xe) {
    return refine_fast(i, ta, tb, guess, te, xe);
  }

  // RHS calls made here (not by the stepper).
  std::int64_t rhs_calls() const { return rhs_; }

 private:
  // Slopes of all g along the trajectory at (t, x) with ẋ = f and g(t, x) = g: forward
  // differences along f (one switching evaluation; O(eps·g̈) is ample for a prediction — the
  // Newton steps use central differences, base_point()).
  void slopes_at(double t, const State& x, const State& f, const G& g, double eps, G& out) {
    w_.xs = x + eps * f;
    p_.eval_g(t + eps, w_.xs, w_.gr);
    for (int i = 0; i < p_.nsw; ++i) out[i] = (w_.gr[i] - g[i]) / eps;
  }

  // After a step [t_prev, p_.t] without a sign change (accept_plain() done: p_.x, p_.g0, p_.s0 are the
  // step end; w_.gp/w_.xp0 the step start). Two cheap ways to avoid the straddling step + re-step:
  // * the crossing is just ahead: Newton from the step end (its state and slope are exact,
  //   hops ≤ hop_fraction·h) — returns 1 with the event in (sw, te, xe, ge);
  // * otherwise a crossing predicted inside the next step, from the cubic Hermite of each g over
  //   the step (values and trajectory slopes at both ends) extrapolated over the next step's
  //   proposal, sets t_pred_: the next step ends there (then one of the two Newton paths from
  //   its end locates the event). At most 3 consecutive steps are shortened by predictions that
  //   did not lead to an event (a g approaching 0 tangentially).
  // 0: nothing to do; −1: the state became non-finite.
  int crossing_after_step(double t_prev, bool at_stop, double h_restart, int& sw, double& t_ev, State& xe, G& ge) {
    const bool was_clip = pred_clip_;
    pred_clip_ = false;
    const double h = p_.t - t_prev;
    if (at_stop || p_.nsw == 0 || !(h > 0.0)) return 0;
    const double tol = opt_.event_time_tolerance, eps = 1e-5 * h, d_fwd = hop_fraction * h;
    const State& f1 = st_.last_end_slope();
    // the slopes at the step start: those computed at the previous step's end, if this step
    // continued from there (no event in between)
    const bool have_start_slopes = t_slopes_ == t_prev;
    if (have_start_slopes) w_.gd0 = w_.gd1;
    slopes_at(p_.t, p_.x, f1, p_.g0, eps, w_.gd1);
    t_slopes_ = p_.t;
    int best = -1;
    double best_d = 0.0;
    for (int i = 0; i < p_.nsw; ++i) {
      if (p_.s0[i] == 0 || !(w_.gd1[i] != 0.0)) continue;
      const double d = -p_.g0[i] / w_.gd1[i];
      if (d > 0.0 && (best < 0 || d < best_d)) best = i, best_d = d;
    }
    // the hops stay before the next time event / t_end (handled first); output samples in the
    // hop come from the last step (sample_state: valid slightly beyond its end), so the output
    // grid never changes how the event is located
    const double t_hi = std::min(p_.t + 2.0 * d_fwd, std::min(p_.t_te, opt_.t_end));
    if (best >= 0 && best_d <= d_fwd) {
      double te = 0.0;
      const int r = newton_from(best, p_.t, p_.x, f1, h, p_.t, t_hi, te, xe);
      if (r < 0) return -1;
      if (r > 0) {
        p_.eval_g(te, xe, ge);
        for (int j = 0; j < p_.nsw; ++j)  // another switch crossed as well: the next step sorts it out
          if (j != best && p_.s0[j] != 0 && events::sign_of(ge[j]) != p_.s0[j]) return 0;
        sw = best;
        t_ev = te;
        return 1;
      }
    }
    pred_clips_ = was_clip ? pred_clips_ + 1 : 0;
    if (pred_clips_ >= 3) return 0;
    double horizon = std::min(std::min(p_.t_te, opt_.t_end) - p_.t, h_restart);
    if (!(horizon > 16.0 * tol)) return 0;
    if (!have_start_slopes) slopes_at(t_prev, w_.xp0, st_.last_start_slope(), w_.gp, eps, w_.gd0);
    const double smax = 1.0 + horizon / h;
    double best_t = ode::never;
    for (int i = 0; i < p_.nsw; ++i) {
      if (p_.s0[i] == 0) continue;
      // cubic Hermite in θ = (τ − t_prev)/h: p(0) = g(t_prev), p(1) = g(p_.t), p' = h·ġ
      const double p0 = w_.gp[i], p1 = p_.g0[i], m0 = h * w_.gd0[i], m1 = h * w_.gd1[i];
      if (!std::isfinite(p0 + p1 + m0 + m1)) continue;
      auto p = [&](double th) {
        const double t2 = th * th, t3 = t2 * th;
        return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * p1 +
               (t3 - t2) * m1;
      };
      // far from a crossing (linear estimate from the step end beyond two proposals, and the
      // cubic keeps its sign at the horizon): no scan
      const double d_lin = -p1 / w_.gd1[i];
      if (!(d_lin > 0.0 && d_lin < 2.0 * horizon) && events::sign_of(p(smax)) == p_.s0[i]) continue;
      constexpr int pieces = 8;
      double lo = 1.0;
      for (int k = 1; k <= pieces; ++k) {
        const double hi = 1.0 + (smax - 1.0) * k / pieces;
        if (events::sign_of(p(hi)) == p_.s0[i]) {
          lo = hi;
          continue;
        }
        // p(a) pre-crossing sign, p(b) not; bisection to 1e-6·h only: the extrapolation itself
        // is good to ~1e-3·h, the Newton location from the step end does the rest
        double a = lo, b = hi;
        for (int it = 0; it < 60 && (b - a) > 1e-6; ++it) {
          const double c = 0.5 * (a + b);
          (events::sign_of(p(c)) == p_.s0[i] ? a : b) = c;
        }
        best_t = std::min(best_t, t_prev + 0.5 * (a + b) * h);
        break;
      }
    }
    if (best_t > p_.t + 16.0 * tol) t_pred_ = best_t;
    return 0;
  }

  // After an event (the new mode's switches and signs are set by rebase()): the first step has
  // no history for the cubic prediction, so a crossing inside it would cost the straddling step
  // and a re-step. Linear prediction from g and its trajectory slope at the event point instead,
  // with f there computed here and handed to the stepper as its k1 (no extra RHS call when the
  // stepper was reset; `fresh` = false: the k1 cache is still valid and is used as it is).
  void predict_after_event(bool fresh, double h_restart) {
    t_pred_ = ode::never;
    t_slopes_ = std::nan("");
    if (!opt_.newton_event_location || p_.nsw == 0) return;
    if (fresh) {
      sys_.rhs(p_.t, p_.x.data(), w_.fe.data(), p_.mode);
      ++rhs_;
      st_.seed_slope(p_.t, p_.x, p_.mode, w_.fe);
    } else {
      w_.fe = st_.last_end_slope();
    }
    if (!w_.fe.allFinite()) return;
    const double tol = opt_.event_time_tolerance;
    const double horizon = std::min(std::min(p_.t_te, opt_.t_end) - p_.t, h_restart);
    if (!(horizon > 16.0 * tol)) return;
    const double eps = 1e-5 * horizon, dq = 1e-3 * horizon;
    slopes_at(p_.t, p_.x, w_.fe, p_.g0, eps, w_.gd1);
    t_slopes_ = p_.t;  // the next step starts here with k1 = w_.fe: its start slopes
    // no g heading for 0 within two proposals (linear estimate): no prediction, no RHS call
    bool near = false;
    for (int i = 0; i < p_.nsw; ++i) {
      const double d = -p_.g0[i] / w_.gd1[i];
      near = near || (d > 0.0 && d < 2.0 * horizon);
    }
    if (!near) return;
    // curvature of each g along the trajectory: slopes again at an Euler point dq ahead (one RHS
    // call). A linear prediction overshot the accelerating Mach/altitude crossings of V2 by
    // 10–15% of the step (each overshoot beyond the Newton hop range costs a re-step).
    w_.xq = p_.x + dq * w_.fe;
    sys_.rhs(p_.t + dq, w_.xq.data(), w_.fm.data(), p_.mode);
    ++rhs_;
    if (!w_.fm.allFinite()) return;
    p_.eval_g(p_.t + dq, w_.xq, w_.gq);
    slopes_at(p_.t + dq, w_.xq, w_.fm, w_.gq, eps, w_.gd0);
    double best_t = ode::never;
    for (int i = 0; i < p_.nsw; ++i) {
      // A switch just handled has no reference sign yet (p_.s0 = 0), but after a mode change its
      // g may measure the next boundary: predicted as well when its root is not the event's.
      const double g = p_.g0[i], g1 = w_.gd1[i], g2 = (w_.gd0[i] - w_.gd1[i]) / dq;
      if (!std::isfinite(g + g1 + g2) || g == 0.0) continue;
      // first d > 0 with g + g1·d + g2·d²/2 = 0 (the quadratic along the trajectory)
      double d = ode::never;
      const double a = 0.5 * g2, disc = g1 * g1 - 4.0 * a * g;
      if (std::abs(a) * horizon <= 1e-12 * std::abs(g1)) {
        if (g1 != 0.0) d = -g / g1;
      } else if (disc >= 0.0) {
        const double q = -0.5 * (g1 + std::copysign(std::sqrt(disc), g1));
        const double r1 = q / a, r2 = q != 0.0 ? g / q : ode::never;
        for (double r : {r1, r2})
          if (r > 0.0 && r < d) d = r;
      }
      if (d > 16.0 * tol && d < horizon) best_t = std::min(best_t, p_.t + d);
    }
    t_pred_ = best_t;
  }

  // x(τ1 + d) from (τ1, x1, f1) by the explicit midpoint rule (one RHS call) — or, for
  // |d| ≤ 1e-7·h (h: the step the base lies in; typically the tol/4 bracket hops after Newton
  // has converged), by the Euler step x1 + d·f1 (no RHS call): its local error d²|ẍ|/2 is
  // ~1e-14·(h/T)²·|x| for a solution with time scale T, below any step's own error.
  void mini_step(double tau1, double d, State& out) {
    if (std::abs(d) <= 1e-7 * h_newton_) {
      out = w_.x1 + d * w_.f1;
      return;
    }
    w_.xm = w_.x1 + (0.5 * d) * w_.f1;
    sys_.rhs(tau1 + 0.5 * d, w_.xm.data(), w_.fm.data(), p_.mode);
    ++rhs_;
    out = w_.x1 + d * w_.fm;
  }

  // At the base point (τ1, w_.x1): g_i, w_.f1 = f(τ1, x1) (one RHS call) and the slope of g_i along
  // the trajectory by a central difference along f1 (the O(ε²) position terms cancel).
  bool base_point(int i, double tau1, double h, double& g1, double& slope, bool with_rhs) {
    p_.eval_g(tau1, w_.x1, w_.gr);
    g1 = w_.gr[i];
    if (with_rhs) {
      sys_.rhs(tau1, w_.x1.data(), w_.f1.data(), p_.mode);
      ++rhs_;
    }
    if (!std::isfinite(g1) || !w_.f1.allFinite()) return false;
    const double eps = 1e-5 * h;
    w_.xs = w_.x1 + eps * w_.f1;
    p_.eval_g(tau1 + eps, w_.xs, w_.gr);
    const double gp = w_.gr[i];
    w_.xs = w_.x1 - eps * w_.f1;
    p_.eval_g(tau1 - eps, w_.xs, w_.gr);
    slope = (gp - w_.gr[i]) / (2.0 * eps);
    return std::isfinite(slope) && slope != 0.0;
  }

  // x(τ1 + d) from (τ1, x1, f1) by the classical RK4 step (three RHS calls).
  void rk4_step(double tau1, double d, State& out) {
    classical_rk4(sys_, p_.mode, tau1, w_.x1, d, w_.f1, w_.k2, w_.k3, w_.k4, w_.xm, out);
    rhs_ += 3;
  }

  // 1: located (te, xe: post-crossing end of a verified bracket ≤ tol); 0: use the fallback;
  // −1: the state became non-finite.
  int refine_fast(int i, double ta, double tb, double guess, double& te, State& xe) {
    {
      if (!opt_.newton_event_location) return 0;
      const double tol = opt_.event_time_tolerance;
      const double h = tb - p_.t;
      if (!(guess > ta && guess < tb) || !(tol > 0.0) || !(h > 4.0 * tol)) return 0;
      if (st_.state_at(sys_, p_.mode, guess, w_.x1) != StepStatus::ok) return -1;
      sys_.rhs(guess, w_.x1.data(), w_.f1.data(), p_.mode);
      ++rhs_;
      return newton(i, guess, h, ta, tb, te, xe);
    }
  }

  // Newton from a base point the last step has computed exactly (its end t1: state x1, slope
  // f1), limits [ta, tb] for the hops. Same result codes as refine_fast().
  int newton_from(int i, double t1, const State& x1, const State& f1, double h, double ta,
                  double tb, double& te, State& xe) {
    w_.x1 = x1;
    w_.f1 = f1;
    return newton(i, t1, h, ta, tb, te, xe);
  }

  // Newton on the trajectory from the base (τ1, w_.x1, w_.f1 = f(τ1, w_.x1)), hops ≤ hop_fraction·h inside
  // (ta, tb).
  int newton(int i, double tau1, double h, double ta, double tb, double& te, State& xe) {
    h_newton_ = h;
    {
      const double tol = opt_.event_time_tolerance;
      double g1 = 0.0, slope = 0.0;
      if (!w_.f1.allFinite() || !base_point(i, tau1, h, g1, slope, false)) return 0;
      const double d_mid = 1e-5 * h, d_rk4 = hop_fraction * h;
      const int s_pre = p_.s0[i];
      double tr = tau1 - g1 / slope;
      for (int round = 0; round < 5; ++round) {
        const double tp = tr + 0.25 * tol, tm = tr - 0.25 * tol;
        if (!(tm > ta && tp < tb)) return 0;
        if (!(std::abs(tr - tau1) <= d_mid)) {
          // Newton correction too long for the midpoint rule: move the base point there by one
          // classical RK4 step (3 RHS calls, k1 = f1; local error O(d⁵·x⁽⁵⁾)) and iterate.
          if (!(std::abs(tr - tau1) <= d_rk4)) return 0;
          rk4_step(tau1, tr - tau1, w_.xp);
          w_.x1 = w_.xp;
          tau1 = tr;
          if (!base_point(i, tau1, h, g1, slope, true)) return 0;
          tr = tau1 - g1 / slope;
          continue;
        }
        mini_step(tau1, tp - tau1, w_.xp);
        p_.eval_g(tp, w_.xp, w_.gr);
        const double g_post = w_.gr[i];
        if (!std::isfinite(g_post)) return 0;
        double g_pre = 0.0;
        if (events::sign_of(g_post) != s_pre) {
          mini_step(tau1, tm - tau1, w_.xq);
          p_.eval_g(tm, w_.xq, w_.gr);
          g_pre = w_.gr[i];
          if (!std::isfinite(g_pre)) return 0;
          if (events::sign_of(g_pre) == s_pre) {  // verified bracket [tm, tp], width tol/2
            if (!w_.xp.allFinite()) return -1;
            te = tp;
            xe = w_.xp;
            return 1;
          }
        }
        // Newton missed (g resolved only to its round-off, or the midpoint trajectory's root
        // differs from the Newton estimate): bracket_root() on the midpoint trajectory from
        // (τ1, x1) — one RHS call per trial instead of stages − 1. The bracket is found by
        // stepping outward from the failed end by doubling steps.
        const bool root_after = events::sign_of(g_post) == s_pre;
        if (!root_after) w_.xp = w_.xq;  // the post-crossing end is tm (state w_.xq)
        double lo = root_after ? tp : 0.0, glo = g_post, hi = root_after ? 0.0 : tm, ghi = g_pre;
        double step = std::max(2.0 * std::abs((root_after ? g_post : g_pre) / slope), tol);
        bool found = false;
        for (int k = 0; k < 20 && !found; ++k, step *= 2.0) {
          const double tk = root_after ? lo + step : hi - step;
          if (!(tk > ta && tk < tb) || !(std::abs(tk - tau1) <= d_mid)) return 0;
          mini_step(tau1, tk - tau1, w_.xq);
          p_.eval_g(tk, w_.xq, w_.gr);
          const double gk = w_.gr[i];
          if (!std::isfinite(gk)) return 0;
          const bool pre = events::sign_of(gk) == s_pre;
          if (root_after) {
            if (pre) lo = tk, glo = gk;
            else hi = tk, ghi = gk, w_.xp = w_.xq, found = true;
          } else {
            if (pre) lo = tk, glo = gk, found = true;
            else hi = tk, ghi = gk, w_.xp = w_.xq;
          }
        }
        if (!found) return 0;
        auto gm = [&](double tau) {
          mini_step(tau1, tau - tau1, w_.xq);
          p_.eval_g(tau, w_.xq, w_.gr);
          return w_.gr[i];
        };
        auto on_post = [&](double) { w_.xp = w_.xq; };
        const events::RootBracket rb = events::bracket_root(gm, lo, glo, hi, ghi, tol, tr, on_post, 60);
        if (!rb.finite || !rb.converged) return 0;
        if (!w_.xp.allFinite()) return -1;
        te = rb.tb;
        xe = w_.xp;
        return 1;
      }
      return 0;
    }
  }

  // Longest RK4 hop of the Newton location, as a fraction of the step h it starts from. The
  // hop's local error is ~|x|(d/T)^5/120 for a solution with time scale T, while the step's own
  // is ~|x|·rtol with h/T ≈ rtol^(1/8) for an 8(7) pair (0.056 at 1e-10, 0.032 at 1e-12): at
  // d = 0.01·h that is 5e-19·|x| (1e-10) and 3e-20·|x| (1e-12), far below the step's error
  // for rtol ≥ 1e-15; a smaller limit makes a prediction that lands just short of a crossing
  // cost another full step.
  static constexpr double hop_fraction = 1e-2;

  // Scratch of the prediction and the Newton location.
  struct Workspace {
    State x1 = State::Zero(), f1 = State::Zero();  // Newton base point and its slope
    State xm = State::Zero(), fm = State::Zero();  // midpoint / RK4 stage
    State k2 = State::Zero(), k3 = State::Zero(), k4 = State::Zero();  // RK4 hop stages
    State xp = State::Zero(), xq = State::Zero();  // bracket ends (post / pre crossing)
    State xs = State::Zero();                       // slope differences
    State xp0 = State::Zero(), fe = State::Zero();  // start of the last step; f at an event
    G gr{}, gp{}, gq{}, gd0{}, gd1{};               // g trials; g at the step start; slopes
  };

  const Sys& sys_;
  St& st_;
  const PropagateOptions& opt_;
  const Point& p_;
  Workspace w_;
  std::int64_t rhs_ = 0;
  double t_pred_ = ode::never;
  double t_slopes_ = std::nan("");  // time of the slopes in w_.gd1 (NaN: none valid)
  double h_newton_ = 0.0;           // step size of the current Newton location (mini_step)
  bool pred_clip_ = false;
  int pred_clips_ = 0;
};

}  // namespace trajopt::integrators::rk
