#pragma once
// State-event location on the step the propagation driver (integrators/propagate.hpp) has just
// taken, generic over the stepper: every switch whose sign at the step end differs from its
// reference sign has a root of g_i(τ, dense(τ)) bracketed on the dense output (cheap); the
// earliest is refined to a bracket ≤ PropagateOptions::event_time_tolerance whose ends have full
// accuracy — by the stepper's event predictor when it has one (rk/event_predictor.hpp: Newton
// on the trajectory), else by bracket_root() on g_i(τ, state_at(τ)): for TSI that is root
// finding on the step's own Taylor polynomial, no RHS call. The result is the post-crossing end
// of the bracket (g_i already has its new sign there). If another switch also changed sign by
// then, its root is refined too and the earlier one wins (dense output may misorder close roots).
// Re-triggering: a switch without reference sign (just handled, or g exactly 0) takes it at
// t + δ on the dense output, δ = min(h/2, max(16·event_time_tolerance, 1e-6·h)).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "integrators/events.hpp"
#include "integrators/propagation_state.hpp"
#include "integrators/propagation_types.hpp"
#include "integrators/stepper.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators::detail {

// The event predictor of a stepper without one (TSI, whose state_at() is cheap): nothing is
// predicted, refinement is left to bracket_root() on state_at(). The interface every predictor
// provides (rk::EventPredictor documents what each call does).
template <ode::HybridSystem Sys>
struct NoEventPredictor {
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using G = typename SwitchArrays<Sys>::G;
  template <class St>
  NoEventPredictor(const Sys&, St&, const PropagateOptions&, const PropagationPoint<Sys>&) {}
  double step_end(double t_stop) { return t_stop; }
  bool clipped() const { return false; }
  void forget() {}
  void before_accept() {}
  int after_plain_step(double, bool, double, int&, double&, State&, G&) { return 0; }
  void after_event(bool, double) {}
  int refine_near_end(int, double, const State&, double, double, double&, State&) { return 0; }
  int refine(int, double, double, double, double&, State&) { return 0; }
  std::int64_t rhs_calls() const { return 0; }
};

// St::event_predictor if the stepper provides one, else NoEventPredictor.
template <class St, class Sys>
struct predictor_of {
  using type = NoEventPredictor<Sys>;
};
template <class St, class Sys>
  requires requires { typename St::event_predictor; }
struct predictor_of<St, Sys> {
  using type = typename St::event_predictor;
};

// What the step just taken holds: no state event, the earliest one (switch sw at t; state and
// switching values there in StepWorkspace::xe, ge), or a failure.
struct Crossing {
  enum Kind { none, event, g_not_finite, failed } kind = none;
  int sw = -1;
  double t = 0.0;
};

template <ode::HybridSystem Sys, class St, class Pred>
class StateEventLocator {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using G = typename SwitchArrays<Sys>::G;

  StateEventLocator(const Sys& sys, St& st, const PropagateOptions& opt, PropagationPoint<Sys>& p,
                    StepWorkspace<Sys>& w, Pred& pred)
      : sys_(sys), st_(st), opt_(opt), p_(p), w_(w), pred_(pred) {}

  // The step [p_.t, t1] with end state w_.x_new: g at its end into w_.g1, then the earliest
  // crossing. Undetermined reference signs of p_.s0 are set on the way.
  Crossing in_step(double t1) {
    w_.crossed.fill(false);
    p_.eval_g(t1, w_.x_new, w_.g1);
    if (!g_finite(w_.g1)) return {Crossing::g_not_finite};
    // left bracket end per switch
    bool any_undetermined = false;
    for (int i = 0; i < p_.nsw; ++i) {
      w_.ta[i] = p_.t;
      w_.ga[i] = p_.g0[i];
      if (p_.s0[i] == 0) any_undetermined = true;
    }
    if (any_undetermined) {
      const double hs = t1 - p_.t;
      const double delta = std::min(0.5 * hs, std::max(16.0 * opt_.event_time_tolerance, 1e-6 * hs));
      const double td = p_.t + delta;
      st_.dense(td, w_.xs);
      p_.eval_g(td, w_.xs, w_.gr);
      for (int i = 0; i < p_.nsw; ++i) {
        if (p_.s0[i] != 0) continue;
        const int sd = std::isfinite(w_.gr[i]) ? events::sign_of(w_.gr[i]) : 0;
        if (sd != 0) {
          p_.s0[i] = sd;
          w_.ta[i] = td;
          w_.ga[i] = w_.gr[i];
        } else {
          p_.s0[i] = events::sign_of(w_.g1[i]);  // no information: no crossing in this step
        }
      }
    }
    // candidates: sign at the end differs from the reference sign
    int best = -1;
    double best_td = 0.0;
    for (int i = 0; i < p_.nsw; ++i) {
      if (p_.s0[i] == 0 || events::sign_of(w_.g1[i]) == p_.s0[i]) continue;
      auto gd = [&](double tau) {
        st_.dense(tau, w_.xs);
        p_.eval_g(tau, w_.xs, w_.gr);
        return w_.gr[i];
      };
      const events::RootBracket rb =
          events::bracket_root(gd, w_.ta[i], w_.ga[i], t1, w_.g1[i], opt_.event_time_tolerance);
      const double td = 0.5 * (rb.ta + rb.tb);
      w_.crossed[i] = true;
      w_.td[i] = td;
      if (best < 0 || td < best_td) {
        best = i;
        best_td = td;
      }
    }
    if (best < 0) return {Crossing::none};
    // exact refinement of the earliest dense root
    double te = 0.0;
    if (!refine_switch(best, t1, te, w_.xe)) return {Crossing::failed};
    p_.eval_g(te, w_.xe, w_.ge);
    for (int pass = 0; pass < p_.nsw; ++pass) {  // an exactly earlier crossing of another switch?
      bool changed = false;
      for (int j = 0; j < p_.nsw; ++j) {
        if (j == best || p_.s0[j] == 0 || events::sign_of(w_.ge[j]) == p_.s0[j]) continue;
        double tj = 0.0;
        if (!refine_switch_to(j, te, w_.ge[j], w_.xe, tj, w_.xj)) return {Crossing::failed};
        if (tj < te - opt_.event_time_tolerance) {
          best = j;
          te = tj;
          w_.xe = w_.xj;
          p_.eval_g(te, w_.xe, w_.ge);
          changed = true;
        }
      }
      if (!changed) break;
    }
    return {Crossing::event, best, te};
  }

  bool g_finite(const G& g) const {
    for (int i = 0; i < p_.nsw; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }

 private:
  // Refines switch i over [ta_i, t1] (end state w_.x_new) starting from its dense root: the
  // predictor's Newton location if it has one and succeeds, else bracket_root() on state_at().
  bool refine_switch(int i, double t1, double& te, State& xe) {
    int fast = pred_.refine_near_end(i, t1, w_.x_new, w_.td[i], w_.ta[i], te, xe);
    if (fast == 0) fast = pred_.refine(i, w_.ta[i], t1, w_.td[i], te, xe);
    if (fast > 0) return true;
    if (fast < 0) return false;
    double ga = w_.ga[i];
    if (w_.ta[i] != p_.t) {  // reference point from the dense output: make it exact if possible
      if (st_.state_at(sys_, p_.mode, w_.ta[i], w_.xr) == StepStatus::ok) {
        p_.eval_g(w_.ta[i], w_.xr, w_.gr);
        if (events::sign_of(w_.gr[i]) == p_.s0[i]) ga = w_.gr[i];
      }
    }
    if (!refine(i, w_.ta[i], ga, t1, w_.g1[i], w_.x_new, w_.td[i], te, xe)) return false;
    return true;
  }

  // Refines switch j over [ta_j, tb] where its exact value at tb is gb (state xb).
  bool refine_switch_to(int j, double tb, double gb, const State& xb, double& tj, State& xj) {
    const double guess = w_.crossed[j] && w_.td[j] < tb ? w_.td[j] : 0.5 * (w_.ta[j] + tb);
    const int fast = pred_.refine(j, w_.ta[j], tb, guess, tj, xj);
    if (fast > 0) return true;
    if (fast < 0) return false;
    if (!refine(j, w_.ta[j], w_.ga[j], tb, gb, xb, guess, tj, xj)) return false;
    return true;
  }

  // Exact refinement of switch i on [ta, tb] of the last step; returns the post-crossing time
  // and state in (te, xe). False if the state or g became non-finite.
  bool refine(int i, double ta, double ga, double tb, double gb, const State& xb, double guess,
              double& te, State& xe) {
    xe = xb;
    auto gx = [&](double tau) {
      if (st_.state_at(sys_, p_.mode, tau, w_.xr) != StepStatus::ok) return std::nan("");
      p_.eval_g(tau, w_.xr, w_.gr);
      return w_.gr[i];
    };
    auto on_post = [&](double) { xe = w_.xr; };
    const events::RootBracket rb =
        events::bracket_root(gx, ta, ga, tb, gb, opt_.event_time_tolerance, guess, on_post);
    te = rb.tb;
    return rb.finite;
  }

  const Sys& sys_;
  St& st_;
  const PropagateOptions& opt_;
  PropagationPoint<Sys>& p_;
  StepWorkspace<Sys>& w_;
  Pred& pred_;
};

}  // namespace trajopt::integrators::detail
