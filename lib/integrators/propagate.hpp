#pragma once
// Event-aware propagation driver, generic over the Stepper contract (integrators/stepper.hpp):
// works with rk::FixedStepper / rk::EmbeddedStepper and any other stepper (TSI) that provides
//
//   void reset(double t0, const State& x0, double h0);   h0 ≤ 0 ⇒ the stepper's own default
//   StepStatus step(const Sys&, const Mode&, double t, const State& x, double h_max,
//                   double& h_taken, State& x_new);        0 < h_taken ≤ h_max
//   void dense(double t, State& x) const;                  t ∈ [t, t + h_taken] of the last step
//   StepStatus state_at(const Sys&, const Mode&, double t, State& x);   full accuracy, same range
//   const IntegratorCounters& counters() const;
//   optional: double suggested_step() const;               next step proposal (used for reset)
//   optional: using event_predictor = ...;                 state-event prediction and Newton
//             location (integrators/event_location.hpp has the interface; RK: rk/event_predictor.hpp)
//   optional (explicit RK, `stages`): reset() only drops the k1 cache (skipped after a time
//             event that changed nothing)
//
// What the driver calls, in order, per iteration:
//   1. if t ≥ next time event: sample(before), sys.on_time_event, event, sample(after),
//      stepper.reset(t, x, h_ref) — skipped for explicit RK steppers when the event changed
//      neither x nor the mode (the k1 cache stays valid: no RHS call); if t ≥ t_end:
//      sample(end), stop.
//   2. stepper.step(sys, mode, t, x, h_max = min(next time event, t_end) − t, h, x_new) —
//      so no step ever straddles a time event; the step that reaches it ends exactly on it
//      (t_new is set to the event time, not t + h, to avoid rounding drift).
//   3. sys.switching at (t_new, x_new); a state event in the step is located by
//      integrators/event_location.hpp (bracket on the dense output, refinement on state_at()),
//      with the stepper's event predictor if it has one (rk/event_predictor.hpp: explicit RK
//      steppers end steps at predicted crossings and locate them by Newton on the trajectory,
//      PropagateOptions::newton_event_location). Time events / t_end come first: no hop goes
//      past them. The driver lands on the post-crossing end of the located bracket.
//   4. on the event: dense()/state_at() samples on the grid before the event, sample(before),
//      sys.on_switch(i, direction, t_e, x, mode) for the located switch and — while the mode
//      stays unchanged (byte compare) — for every other switch that crossed at the same
//      instant, event(...) for each, sample(after), stepper.reset(t_e, x, h_ref).
//   Re-triggering: after an event, the switches just handled (and any g that is exactly 0)
//   have no sign at the new start; they take it a little into the next step
//   (integrators/event_location.hpp), so a switch that re-crosses within that distance of an
//   event it just produced is not reported.
//   Limitation: two crossings of the same g_i inside one step (no sign change at the ends) are
//   not seen; the step-size control keeps such steps rare, and systems can split such
//   features into separate switches.
// Numerical trouble never throws: the result carries a status and a message.
#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "integrators/event_location.hpp"
#include "integrators/events.hpp"
#include "integrators/propagation_state.hpp"
#include "integrators/propagation_types.hpp"
#include "integrators/stepper.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators {

namespace detail {

template <ode::HybridSystem Sys, class St, class Obs>
class Propagator {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  using Point = PropagationPoint<Sys>;
  using Signs = typename SwitchArrays<Sys>::Signs;
  static constexpr int MS = SwitchArrays<Sys>::MS;
  using Predictor = typename predictor_of<St, Sys>::type;

  Propagator(const Sys& sys, St& st, const PropagateOptions& opt, Obs& obs)
      : sys_(sys), st_(st), opt_(opt), obs_(obs), p_(sys), pred_(sys, st, opt, p_),
        loc_(sys, st, opt, p_, w_, pred_) {}

  PropagationResult<Sys> run(double t0, const State& x0) {
    c0_ = st_.counters();
    t0_ = p_.t = t0;
    p_.x = x0;
    p_.mode = sys_.initial_mode(t0, x0.data());
    if (!p_.x.allFinite()) return finish(PropagationStatus::non_finite, "initial state is not finite");
    st_.reset(p_.t, p_.x, opt_.initial_step_s);
    obs_.sample(p_.t, p_.x, p_.mode, SampleKind::start);
    if (!rebase()) return finish(PropagationStatus::non_finite, msg("switching function not finite"));
    std::int64_t steps = 0;
    for (;;) {
      if (p_.t >= p_.t_te) {
        if (!handle_time_event()) return result_;
        continue;
      }
      if (p_.t >= opt_.t_end) {
        obs_.sample(p_.t, p_.x, p_.mode, SampleKind::end);
        EventRecord e{p_.t, EventSource::end_time, -1, 0, {true, false, "end_time", ""}};
        obs_.event(e);
        return finish(PropagationStatus::ok, "reached t_end");
      }
      if (steps >= opt_.max_steps)
        return finish(PropagationStatus::max_steps,
                      msg(fmt::format("max_steps = {} reached", opt_.max_steps)));
      if (opt_.stop && opt_.stop->load(std::memory_order_relaxed))
        return finish(PropagationStatus::interrupted, msg("interrupted"));
      if (opt_.progress && steps > 0 && steps % opt_.progress_every == 0) opt_.progress(p_.t);
      const double t_stop = std::min(p_.t_te, opt_.t_end);
      // A predicted state event ends the step there instead of inside it.
      const double t_lim = pred_.step_end(t_stop);
      const double h_max = t_lim - p_.t;
      double h = 0.0;
      const StepStatus s = st_.step(sys_, p_.mode, p_.t, p_.x, h_max, h, w_.x_new);
      if (s != StepStatus::ok) return finish(map(s), msg(fmt::format("stepper: {}", to_string(s))));
      const double t1 = h >= h_max ? t_lim : p_.t + h;
      if (!(h > 0.0) || !(t1 > p_.t))
        return finish(PropagationStatus::step_underflow, msg("step below the time resolution"));
      if constexpr (requires { sys_.diverged(t1, w_.x_new.data()); }) {
        // checked before anything (events, samples) uses the step: it ends at the last good state
        if (const std::string why = sys_.diverged(t1, w_.x_new.data()); !why.empty())
          return finish(PropagationStatus::diverged, fmt::format("state diverged at t = {} s: {}", t1, why));
      }
      ++steps;
      if constexpr (requires { obs_.step(p_.t, p_.x, p_.mode, h, h_max, StepLimit::end); }) {
        const StepLimit limit = pred_.clipped() ? StepLimit::state_event
                                : p_.t_te < opt_.t_end ? StepLimit::time_event : StepLimit::end;
        obs_.step(p_.t, p_.x, p_.mode, t1 - p_.t, h_max, limit);
      }
      if (h < h_max) h_ref_ = h;
      if (!after_step(t1, t1 == t_stop)) return result_;
    }
  }


 private:
  // ---- helpers ----
  // "{}" is the shortest round-trip form (as exact as %.17g, a fraction of its formatting cost:
  // %.17g was ~2% of a V2 propagation)
  std::string msg(std::string_view what) const { return fmt::format("{} at t = {} s", what, p_.t); }

  static PropagationStatus map(StepStatus s) {
    switch (s) {
      case StepStatus::step_underflow: return PropagationStatus::step_underflow;
      case StepStatus::non_finite: return PropagationStatus::non_finite;
      case StepStatus::max_steps: return PropagationStatus::max_steps;
      default: return PropagationStatus::ok;
    }
  }

  const PropagationResult<Sys>& finish(PropagationStatus s, std::string m) {
    result_.status = s;
    result_.message = std::move(m);
    result_.t = p_.t;
    result_.x = p_.x;
    result_.mode = p_.mode;
    const IntegratorCounters& c = st_.counters();
    result_.counters.steps = c.steps - c0_.steps;
    result_.counters.rejected_steps = c.rejected_steps - c0_.rejected_steps;
    result_.counters.rhs_evaluations = c.rhs_evaluations - c0_.rhs_evaluations + pred_.rhs_calls() - sample_rhs_;
    result_.counters.output_rhs_evaluations = sample_rhs_;
    return result_;
  }

  double h_restart() const {
    if constexpr (requires { st_.suggested_step(); }) {
      const double h = st_.suggested_step();
      if (h > 0.0) return h;
    }
    return h_ref_;
  }

  // New reference after the start or an event: switches, their signs, the next time event.
  bool rebase() {
    p_.nsw = std::clamp(static_cast<int>(sys_.num_switches(p_.mode)), 0, Sys::max_switches);
    p_.eval_g(p_.t, p_.x, p_.g0);
    for (int i = 0; i < p_.nsw; ++i) p_.s0[i] = events::sign_of(p_.g0[i]);
    p_.t_te = sys_.next_time_event(p_.t, p_.mode);
    if (!(p_.t_te > p_.t)) p_.t_te = ode::never;  // contract: the first time event strictly after t
    return loc_.g_finite(p_.g0);
  }

  // The state at tk of the last step for an output sample: the step's own interpolant or
  // re-step, which leaves the solution (stepper caches, the next steps) as it is; its RHS calls
  // are counted apart (IntegratorCounters::output_rhs_evaluations).
  void sample_state(double tk, State& xs) {
    const std::int64_t before = st_.counters().rhs_evaluations;
    const bool exact = opt_.exact_samples && st_.state_at(sys_, p_.mode, tk, xs) == StepStatus::ok;
    sample_rhs_ += st_.counters().rhs_evaluations - before;
    if (!exact) st_.dense(tk, xs);
  }

  // Grid samples (the arithmetic grid merged with PropagateOptions::sample_times) in (p_.t, t_hi)
  // or (p_.t, t_hi], from the last step.
  void emit_grid(double t_hi, bool inclusive) {
    const double h = opt_.sample_step_s;
    const auto& ts = opt_.sample_times;
    for (;;) {
      double tg = ode::never;
      if (h > 0.0) {
        tg = t0_ + static_cast<double>(k_grid_) * h;
        while (tg <= p_.t) tg = t0_ + static_cast<double>(++k_grid_) * h;
      }
      while (i_times_ < ts.size() && ts[i_times_] <= p_.t) ++i_times_;
      const double tx = i_times_ < ts.size() ? ts[i_times_] : ode::never;
      const double tk = std::min(tg, tx);
      if (!(tk < ode::never) || tk > t_hi || (!inclusive && tk == t_hi)) return;
      sample_state(tk, w_.xs);
      obs_.sample(tk, w_.xs, p_.mode, SampleKind::grid);
      if (tg == tk) ++k_grid_;
      if (tx == tk) ++i_times_;
    }
  }

  bool handle_time_event() {
    obs_.sample(p_.t, p_.x, p_.mode, SampleKind::event_before);
    EventRecord e;
    e.t = p_.t;
    e.source = EventSource::time_event;
    w_.xs = p_.x;
    const Mode mode_before = p_.mode;
    e.action = sys_.on_time_event(p_.t, p_.x.data(), p_.mode);
    // An explicit RK stepper's reset() only drops its k1 cache (and re-proposes the step it
    // would take anyway): when the event changed neither the state nor the mode, keeping the
    // cache saves the RHS call at the restart and changes nothing else.
    const bool unchanged =
        p_.x == w_.xs && (std::is_empty_v<Mode> ||  // an empty Mode's byte is never written
                      std::memcmp(static_cast<const void*>(&mode_before),
                                  static_cast<const void*>(&p_.mode), sizeof(Mode)) == 0);
    ++result_.events;
    ++result_.time_events;
    obs_.event(e);
    obs_.sample(p_.t, p_.x, p_.mode, SampleKind::event_after);
    if (e.action.terminate) {
      finish(PropagationStatus::terminated, msg(fmt::format("terminated by event '{}'", ode::event_text(sys_, e.action, false).name)));
      return false;
    }
    if (!p_.x.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite after time event"));
      return false;
    }
    if (!(reset_drops_k1_only && unchanged)) st_.reset(p_.t, p_.x, h_restart());
    if (!rebase()) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    pred_.after_event(!unchanged, h_restart());
    return true;
  }


  void accept_plain(double t1, bool at_stop) {
    emit_grid(t1, !at_stop);
    p_.t = t1;
    p_.x = w_.x_new;
    for (int i = 0; i < p_.nsw; ++i) {
      p_.g0[i] = w_.g1[i];
      p_.s0[i] = events::sign_of(w_.g1[i]);
    }
  }

  bool after_step(double t1, bool at_stop) {
    if constexpr (Sys::max_switches == 0) {
      accept_plain(t1, at_stop);
      return true;
    } else {
      return after_step_switches(t1, at_stop);
    }
  }

  bool after_step_switches(double t1, bool at_stop) {
    const Crossing c = loc_.in_step(t1);
    if (c.kind == Crossing::g_not_finite) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    if (c.kind == Crossing::failed) return fail_locate();
    if (c.kind == Crossing::event) return fire_event(c.sw, c.t);
    // no state event: accept the step as it is; the predictor may find one just ahead
    const double t_prev = p_.t;
    pred_.before_accept();
    accept_plain(t1, at_stop);
    int sw = -1;
    double te = 0.0;
    const int fwd = pred_.after_plain_step(t_prev, at_stop, h_restart(), sw, te, w_.xe, w_.ge);
    if (fwd < 0) return fail_locate();
    if (fwd > 0) return fire_event(sw, te);
    return true;
  }

  // The state event of switch `best` at (te, w_.xe) with switching values w_.ge there (p_.s0: the
  // pre-crossing signs, the last step covers te).
  bool fire_event(int best, double te) {
    pred_.forget();
    if (!loc_.g_finite(w_.ge) || !w_.xe.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite at an event"));
      return false;
    }
    // the event
    emit_grid(te, false);
    p_.t = te;
    p_.x = w_.xe;
    obs_.sample(p_.t, p_.x, p_.mode, SampleKind::event_before);
    Signs handled{};
    int n_handled = 0;
    Signs order{};
    int n_order = 0;
    order[static_cast<std::size_t>(n_order++)] = best;
    for (int j = 0; j < p_.nsw; ++j)
      if (j != best && p_.s0[j] != 0 && events::sign_of(w_.ge[j]) != p_.s0[j] && n_order < MS)
        order[static_cast<std::size_t>(n_order++)] = j;
    bool terminate = false;
    std::string term_name;
    for (int q = 0; q < n_order; ++q) {
      const int j = order[q];
      const Mode before = p_.mode;
      EventRecord e;
      e.t = p_.t;
      e.source = EventSource::state_event;
      e.switch_index = j;
      e.direction = -p_.s0[j];
      e.action = sys_.on_switch(j, e.direction, p_.t, p_.x.data(), p_.mode);
      ++result_.events;
      ++result_.state_events;
      handled[static_cast<std::size_t>(n_handled++)] = j;
      obs_.event(e);
      if (e.action.terminate) {
        terminate = true;
        term_name = ode::event_text(sys_, e.action, false).name;
        break;
      }
      if (std::memcmp(static_cast<const void*>(&before), static_cast<const void*>(&p_.mode),
                      sizeof(Mode)) != 0)
        break;  // indices of the remaining switches may mean something else now
    }
    obs_.sample(p_.t, p_.x, p_.mode, SampleKind::event_after);
    if (terminate) {
      finish(PropagationStatus::terminated, msg(fmt::format("terminated by event '{}'", term_name)));
      return false;
    }
    if (!p_.x.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite after event"));
      return false;
    }
    st_.reset(p_.t, p_.x, h_restart());
    if (!rebase()) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    for (int q = 0; q < n_handled; ++q)
      if (handled[q] < p_.nsw) p_.s0[handled[q]] = 0;
    pred_.after_event(true, h_restart());
    return true;
  }


  bool fail_locate() {
    finish(PropagationStatus::non_finite, msg("non-finite value while locating an event"));
    return false;
  }

  // explicit RK (`stages`): reset() only drops the k1 cache
  static constexpr bool reset_drops_k1_only = requires { St::stages; };

  const Sys& sys_;
  St& st_;
  const PropagateOptions& opt_;
  Obs& obs_;
  PropagationResult<Sys> result_;
  IntegratorCounters c0_;
  Point p_;                       // where the propagation is
  StepWorkspace<Sys> w_;          // scratch of the current step
  Predictor pred_;
  StateEventLocator<Sys, St, Predictor> loc_;
  double t0_ = 0.0, h_ref_ = 0.0;
  std::int64_t k_grid_ = 1;
  std::size_t i_times_ = 0;       // next of PropagateOptions::sample_times
  std::int64_t sample_rhs_ = 0;   // stepper RHS calls made for output samples only
};

}  // namespace detail

// Propagates from (t0, x0) in the system's initial mode until t_end, a terminating event or a
// failure. See the header comment for exactly what is called on the stepper and the system.
template <ode::HybridSystem Sys, class Stepper, class Observer = NullObserver>
  requires StepperFor<Stepper, Sys> && PropagationObserver<Observer, Sys>
PropagationResult<Sys> propagate(const Sys& sys, Stepper& stepper, double t0,
                                 const Eigen::Matrix<double, Sys::N, 1>& x0,
                                 const PropagateOptions& opt, Observer& obs) {
  detail::Propagator<Sys, Stepper, Observer> p(sys, stepper, opt, obs);
  return p.run(t0, x0);
}

template <ode::HybridSystem Sys, class Stepper>
  requires StepperFor<Stepper, Sys>
PropagationResult<Sys> propagate(const Sys& sys, Stepper& stepper, double t0,
                                 const Eigen::Matrix<double, Sys::N, 1>& x0,
                                 const PropagateOptions& opt) {
  NullObserver obs;
  return propagate(sys, stepper, t0, x0, opt, obs);
}

}  // namespace trajopt::integrators
