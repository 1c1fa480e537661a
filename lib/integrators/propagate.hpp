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
//   optional (explicit RK, `stages`): last_start_slope(), last_end_slope(), seed_slope(t, x, m, f)
//             — f at both ends of the last step and a k1 hand-over: the predicted event location
//
// What the driver calls, in order, per iteration:
//   1. if t ≥ next time event: sample(before), sys.on_time_event, event, sample(after),
//      stepper.reset(t, x, h_ref) — skipped for explicit RK steppers when the event changed
//      neither x nor the mode (the k1 cache stays valid: no RHS call); if t ≥ t_end:
//      sample(end), stop.
//   2. stepper.step(sys, mode, t, x, h_max = min(next time event, t_end) − t, h, x_new) —
//      so no step ever straddles a time event; the step that reaches it ends exactly on it
//      (t_new is set to the event time, not t + h, to avoid rounding drift).
//   3. sys.switching at (t_new, x_new). For every switch whose sign differs from the step
//      start: a root of g_i(τ, dense(τ)) is bracketed on the dense output (cheap), the earliest
//      one is then refined to a bracket ≤ event_time_tolerance whose ends have full accuracy.
//      With PropagateOptions::newton_event_location (the default), explicit RK steppers
//      (state_at() = a re-step, stages − 1 RHS calls) avoid most straddling steps: after each
//      step without a crossing, a crossing predicted inside the next step (cubic Hermite of g
//      over the step from its values and trajectory slopes, extrapolated; after an event:
//      quadratic from g, ġ, g̈ at the event point, predict_after_event()) ends that step there;
//      a crossing just ahead of or just behind a step end (≤ hop_fraction·h) is located by
//      Newton on the trajectory from the step end, whose state and slope the step computed
//      anyway (crossing_after_step(), newton_from()) — ~2–8 RHS calls per event, including the
//      restart. A step that straddles a crossing farther inside costs ONE re-step to the dense
//      root, then Newton from that exact point (refine_fast()). Time events / t_end come first:
//      no hop goes past them.
//      Otherwise, and in the rare case the Newton path gives up: bracket_root() on
//      g_i(τ, state_at(τ)). The driver lands on the *post-crossing* end of the bracket (g_i
//      already has its new sign there, so a system that selects its mode from the state sees
//      the new side). If another switch also changed sign by then, its root is refined too
//      and the earlier one wins (dense output may misorder close roots).
//   4. on the event: dense()/state_at() samples on the grid before the event, sample(before),
//      sys.on_switch(i, direction, t_e, x, mode) for the located switch and — while the mode
//      stays unchanged (byte compare) — for every other switch that crossed at the same
//      instant, event(...) for each, sample(after), stepper.reset(t_e, x, h_ref).
//   Re-triggering: after an event, the switches just handled (and any g that is exactly 0)
//   have no sign at the new start; their reference sign is taken at t + δ on the dense output
//   of the next step, δ = min(h/2, max(16·event_time_tolerance, 1e-6·h)). A switch that
//   re-crosses within δ of an event it just produced is therefore not reported.
//   Limitation: two crossings of the same g_i inside one step (no sign change at the ends) are
//   not seen; the step-size control keeps such steps rare, and systems can split such
//   features into separate switches.
// Numerical trouble never throws: the result carries a status and a message.
#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <span>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>

#include "integrators/events.hpp"
#include "integrators/stepper.hpp"
#include "ode/hybrid_system.hpp"

namespace trajopt::integrators {

enum class PropagationStatus {
  ok,              // reached t_end
  terminated,      // an event returned EventAction::terminate
  step_underflow,  // the stepper needed a step below its minimum
  non_finite,      // NaN/Inf in the state, the right-hand side or a switching function
  diverged,        // a finite state the system calls impossible (Sys::diverged, e.g. faster than light)
  max_steps,       // PropagateOptions::max_steps accepted steps without finishing
  interrupted,     // PropagateOptions::stop was raised (SIGINT/SIGTERM in the app)
};

constexpr std::string_view to_string(PropagationStatus s) {
  switch (s) {
    case PropagationStatus::ok: return "ok";
    case PropagationStatus::terminated: return "terminated";
    case PropagationStatus::step_underflow: return "step_underflow";
    case PropagationStatus::non_finite: return "non_finite";
    case PropagationStatus::diverged: return "diverged";
    case PropagationStatus::max_steps: return "max_steps";
    case PropagationStatus::interrupted: return "interrupted";
  }
  return "unknown";
}

// The statuses that mean the numbers went wrong (not a budget or a request that ended it).
constexpr bool is_numerical_failure(PropagationStatus s) {
  return s == PropagationStatus::non_finite || s == PropagationStatus::diverged || s == PropagationStatus::step_underflow;
}

struct PropagateOptions {
  double t_end = ode::never;           // hard stop; the last step lands exactly on it
  double sample_step_s = 0.0;          // output grid t0 + k·sample_step_s; 0 = events and ends only
  // Extra sample instants (increasing; those in (t0, t_end] are emitted with the grid, an instant
  // on the grid once). The caller keeps the values alive during propagate().
  std::span<const double> sample_times{};
  std::int64_t max_steps = 10'000'000; // accepted steps in this propagation
  // Polled before every step; when raised the propagation ends there (status interrupted),
  // with the state reached so far. nullptr: never.
  const std::atomic<bool>* stop = nullptr;
  // Called with the current time every progress_every accepted steps (progress lines of long
  // propagations; the callee decides whether to print). Empty: never.
  std::function<void(double)> progress;
  std::int64_t progress_every = 4096;
  double event_time_tolerance = 1e-12; // final bracket width of a located state event [s]
  double initial_step_s = 0.0;         // passed to Stepper::reset; ≤ 0 = stepper default
  // Grid samples by state_at() (full method accuracy, stages − 1 RHS calls per sample) when true;
  // by the cubic Hermite dense() (O(h⁴), free) when false. Default: accuracy.
  bool exact_samples = true;
  // State-event location for explicit RK steppers: false = bracket_root() on state_at() re-steps
  // (~3–4 re-steps, ~40–60 RHS calls per RKF7(8) event); true = crossings predicted from the
  // switching functions' trajectory slopes so that a step ends near them, then Newton on the
  // trajectory from an exact point (the step end, or one re-step to the dense root when a step
  // straddles a crossing) with short RK4 / midpoint hops — same ≤ event_time_tolerance verified
  // bracket, ~2–8 RHS calls per event when the prediction lands (see crossing_after_step()).
  // Results differ from the bracket_root() path by the integrator's truncation level (a
  // different step sequence), not by the event tolerance.
  bool newton_event_location = true;
};

enum class SampleKind { start, grid, event_before, event_after, end };
// What bounded the step the driver offered the stepper (h_max): the next time event, the end
// time, or a state-event crossing predicted from the previous step (predict_crossing()).
enum class StepLimit { time_event, end, state_event };
enum class EventSource { time_event, state_event, end_time };

struct EventRecord {
  double t = 0.0;
  EventSource source = EventSource::time_event;
  int switch_index = -1;  // state events: i of g_i (in the mode before the event)
  int direction = 0;      // state events: +1 rising, −1 falling
  ode::EventAction action;  // end_time: {terminate, record = false, name "end_time"}
};

template <ode::HybridSystem Sys>
struct PropagationResult {
  using State = Eigen::Matrix<double, Sys::N, 1>;
  PropagationStatus status = PropagationStatus::ok;
  std::string message;
  double t = 0.0;  // final time (last good state on failure)
  State x = State::Zero();
  typename Sys::Mode mode{};
  IntegratorCounters counters;    // of this propagation only (includes event refinement)
  std::int64_t events = 0;        // on_switch + on_time_event calls
  std::int64_t state_events = 0;
  std::int64_t time_events = 0;
  bool success() const {
    return status == PropagationStatus::ok || status == PropagationStatus::terminated;
  }
};

// Observer: receives samples (t, x, mode, kind) and events. Called from the driver only.
// Optionally also every step: obs.step(t, x, mode, h, h_max, limit) — the step from (t, x) as the
// stepper took it (h ≤ h_max; a state event found inside it then ends it earlier, at the next
// step's start), h_max the limit offered, bounded by `limit`.
template <class Obs, class Sys>
concept PropagationObserver =
    requires(Obs& o, double t, const Eigen::Matrix<double, Sys::N, 1>& x,
             const typename Sys::Mode& m, const EventRecord& e) {
      o.sample(t, x, m, SampleKind::grid);
      o.event(e);
    };

struct NullObserver {
  template <class X, class M>
  void sample(double, const X&, const M&, SampleKind) {}
  void event(const EventRecord&) {}
};

template <class St, class Sys>
concept StepperFor = requires(St& s, const St& cs, const Sys& sys, const typename Sys::Mode& m,
                              double t, const Eigen::Matrix<double, Sys::N, 1>& x,
                              Eigen::Matrix<double, Sys::N, 1>& xo, double& h) {
  s.reset(t, x, t);
  { s.step(sys, m, t, x, t, h, xo) } -> std::same_as<StepStatus>;
  cs.dense(t, xo);
  { s.state_at(sys, m, t, xo) } -> std::same_as<StepStatus>;
  { cs.counters() } -> std::convertible_to<const IntegratorCounters&>;
};

namespace detail {

template <ode::HybridSystem Sys, class St, class Obs>
class Propagator {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  static constexpr int MS = Sys::max_switches > 0 ? Sys::max_switches : 1;
  using G = std::array<double, MS>;

  Propagator(const Sys& sys, St& st, const PropagateOptions& opt, Obs& obs)
      : sys_(sys), st_(st), opt_(opt), obs_(obs) {}

  PropagationResult<Sys> run(double t0, const State& x0) {
    c0_ = st_.counters();
    t0_ = t_ = t0;
    x_ = x0;
    mode_ = sys_.initial_mode(t0, x0.data());
    if (!x_.allFinite()) return finish(PropagationStatus::non_finite, "initial state is not finite");
    st_.reset(t_, x_, opt_.initial_step_s);
    obs_.sample(t_, x_, mode_, SampleKind::start);
    if (!rebase()) return finish(PropagationStatus::non_finite, msg("switching function not finite"));
    std::int64_t steps = 0;
    for (;;) {
      if (t_ >= t_te_) {
        if (!handle_time_event()) return result_;
        continue;
      }
      if (t_ >= opt_.t_end) {
        obs_.sample(t_, x_, mode_, SampleKind::end);
        EventRecord e{t_, EventSource::end_time, -1, 0, {true, false, "end_time", ""}};
        obs_.event(e);
        return finish(PropagationStatus::ok, "reached t_end");
      }
      if (steps >= opt_.max_steps)
        return finish(PropagationStatus::max_steps,
                      msg(fmt::format("max_steps = {} reached", opt_.max_steps)));
      if (opt_.stop && opt_.stop->load(std::memory_order_relaxed))
        return finish(PropagationStatus::interrupted, msg("interrupted"));
      if (opt_.progress && steps > 0 && steps % opt_.progress_every == 0) opt_.progress(t_);
      const double t_stop = std::min(t_te_, opt_.t_end);
      // A predicted state event (predict_crossing()) ends the step there instead of inside it.
      pred_clip_ = t_pred_ > t_ && t_pred_ < t_stop;
      const double t_lim = pred_clip_ ? t_pred_ : t_stop;
      t_pred_ = ode::never;
      const double h_max = t_lim - t_;
      double h = 0.0;
      const StepStatus s = st_.step(sys_, mode_, t_, x_, h_max, h, x_new_);
      if (s != StepStatus::ok) return finish(map(s), msg(fmt::format("stepper: {}", to_string(s))));
      const double t1 = h >= h_max ? t_lim : t_ + h;
      if (!(h > 0.0) || !(t1 > t_))
        return finish(PropagationStatus::step_underflow, msg("step below the time resolution"));
      if constexpr (requires { sys_.diverged(t1, x_new_.data()); }) {
        // checked before anything (events, samples) uses the step: it ends at the last good state
        if (const std::string why = sys_.diverged(t1, x_new_.data()); !why.empty())
          return finish(PropagationStatus::diverged, fmt::format("state diverged at t = {} s: {}", t1, why));
      }
      ++steps;
      if constexpr (requires { obs_.step(t_, x_, mode_, h, h_max, StepLimit::end); }) {
        const StepLimit limit = pred_clip_ ? StepLimit::state_event
                                : t_te_ < opt_.t_end ? StepLimit::time_event : StepLimit::end;
        obs_.step(t_, x_, mode_, t1 - t_, h_max, limit);
      }
      if (h < h_max) h_ref_ = h;
      if (!after_step(t1, t1 == t_stop)) return result_;
    }
  }

 private:
  // ---- helpers ----
  // "{}" is the shortest round-trip form (as exact as %.17g, a fraction of its formatting cost:
  // %.17g was ~2% of a V2 propagation)
  std::string msg(std::string_view what) const { return fmt::format("{} at t = {} s", what, t_); }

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
    result_.t = t_;
    result_.x = x_;
    result_.mode = mode_;
    const IntegratorCounters& c = st_.counters();
    result_.counters.steps = c.steps - c0_.steps;
    result_.counters.rejected_steps = c.rejected_steps - c0_.rejected_steps;
    result_.counters.rhs_evaluations = c.rhs_evaluations - c0_.rhs_evaluations + driver_rhs_ - sample_rhs_;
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

  void eval_g(double t, const State& x, G& g) const {
    if (nsw_ > 0) sys_.switching(t, x.data(), mode_, g.data());
  }

  bool g_finite(const G& g) const {
    for (int i = 0; i < nsw_; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }

  // New reference after the start or an event: switches, their signs, the next time event.
  bool rebase() {
    nsw_ = std::clamp(static_cast<int>(sys_.num_switches(mode_)), 0, Sys::max_switches);
    eval_g(t_, x_, g0_);
    for (int i = 0; i < nsw_; ++i) s0_[i] = events::sign_of(g0_[i]);
    t_te_ = sys_.next_time_event(t_, mode_);
    if (!(t_te_ > t_)) t_te_ = ode::never;  // contract: the first time event strictly after t
    return g_finite(g0_);
  }

  // The state at tk of the last step for an output sample: the step's own interpolant or
  // re-step, which leaves the solution (stepper caches, the next steps) as it is; its RHS calls
  // are counted apart (IntegratorCounters::output_rhs_evaluations).
  void sample_state(double tk, State& xs) {
    const std::int64_t before = st_.counters().rhs_evaluations;
    const bool exact = opt_.exact_samples && st_.state_at(sys_, mode_, tk, xs) == StepStatus::ok;
    sample_rhs_ += st_.counters().rhs_evaluations - before;
    if (!exact) st_.dense(tk, xs);
  }

  // Grid samples (the arithmetic grid merged with PropagateOptions::sample_times) in (t_, t_hi)
  // or (t_, t_hi], from the last step.
  void emit_grid(double t_hi, bool inclusive) {
    const double h = opt_.sample_step_s;
    const auto& ts = opt_.sample_times;
    for (;;) {
      double tg = ode::never;
      if (h > 0.0) {
        tg = t0_ + static_cast<double>(k_grid_) * h;
        while (tg <= t_) tg = t0_ + static_cast<double>(++k_grid_) * h;
      }
      while (i_times_ < ts.size() && ts[i_times_] <= t_) ++i_times_;
      const double tx = i_times_ < ts.size() ? ts[i_times_] : ode::never;
      const double tk = std::min(tg, tx);
      if (!(tk < ode::never) || tk > t_hi || (!inclusive && tk == t_hi)) return;
      sample_state(tk, xs_);
      obs_.sample(tk, xs_, mode_, SampleKind::grid);
      if (tg == tk) ++k_grid_;
      if (tx == tk) ++i_times_;
    }
  }

  bool handle_time_event() {
    obs_.sample(t_, x_, mode_, SampleKind::event_before);
    EventRecord e;
    e.t = t_;
    e.source = EventSource::time_event;
    xs_ = x_;
    const Mode mode_before = mode_;
    e.action = sys_.on_time_event(t_, x_.data(), mode_);
    // An explicit RK stepper's reset() only drops its k1 cache (and re-proposes the step it
    // would take anyway): when the event changed neither the state nor the mode, keeping the
    // cache saves the RHS call at the restart and changes nothing else.
    const bool unchanged =
        x_ == xs_ && (std::is_empty_v<Mode> ||  // an empty Mode's byte is never written
                      std::memcmp(static_cast<const void*>(&mode_before),
                                  static_cast<const void*>(&mode_), sizeof(Mode)) == 0);
    ++result_.events;
    ++result_.time_events;
    obs_.event(e);
    obs_.sample(t_, x_, mode_, SampleKind::event_after);
    if (e.action.terminate) {
      finish(PropagationStatus::terminated, msg(fmt::format("terminated by event '{}'", ode::event_text(sys_, e.action, false).name)));
      return false;
    }
    if (!x_.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite after time event"));
      return false;
    }
    if (!(costly_state_at && unchanged)) st_.reset(t_, x_, h_restart());
    if (!rebase()) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    if constexpr (fast_rk) predict_after_event(!unchanged);
    return true;
  }

  // Exact refinement of switch i on [ta, tb] of the last step; returns the post-crossing time
  // and state in (te, xe). False if the state or g became non-finite.
  bool refine(int i, double ta, double ga, double tb, double gb, const State& xb, double guess,
              double& te, State& xe) {
    xe = xb;
    auto gx = [&](double tau) {
      if (st_.state_at(sys_, mode_, tau, xr_) != StepStatus::ok) return std::nan("");
      eval_g(tau, xr_, gr_);
      return gr_[i];
    };
    auto on_post = [&](double) { xe = xr_; };
    const events::RootBracket rb =
        events::bracket_root(gx, ta, ga, tb, gb, opt_.event_time_tolerance, guess, on_post);
    te = rb.tb;
    return rb.finite;
  }

  void accept_plain(double t1, bool at_stop) {
    emit_grid(t1, !at_stop);
    t_ = t1;
    x_ = x_new_;
    for (int i = 0; i < nsw_; ++i) {
      g0_[i] = g1_[i];
      s0_[i] = events::sign_of(g1_[i]);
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
    crossed_.fill(false);
    eval_g(t1, x_new_, g1_);
    if (!g_finite(g1_)) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    // left bracket end per switch
    bool any_undetermined = false;
    for (int i = 0; i < nsw_; ++i) {
      ta_[i] = t_;
      ga_[i] = g0_[i];
      if (s0_[i] == 0) any_undetermined = true;
    }
    if (any_undetermined) {
      const double hs = t1 - t_;
      const double delta = std::min(0.5 * hs, std::max(16.0 * opt_.event_time_tolerance, 1e-6 * hs));
      const double td = t_ + delta;
      st_.dense(td, xs_);
      eval_g(td, xs_, gr_);
      for (int i = 0; i < nsw_; ++i) {
        if (s0_[i] != 0) continue;
        const int sd = std::isfinite(gr_[i]) ? events::sign_of(gr_[i]) : 0;
        if (sd != 0) {
          s0_[i] = sd;
          ta_[i] = td;
          ga_[i] = gr_[i];
        } else {
          s0_[i] = events::sign_of(g1_[i]);  // no information: no crossing in this step
        }
      }
    }
    // candidates: sign at the end differs from the reference sign
    int best = -1;
    double best_td = 0.0;
    for (int i = 0; i < nsw_; ++i) {
      if (s0_[i] == 0 || events::sign_of(g1_[i]) == s0_[i]) continue;
      auto gd = [&](double tau) {
        st_.dense(tau, xs_);
        eval_g(tau, xs_, gr_);
        return gr_[i];
      };
      const events::RootBracket rb =
          events::bracket_root(gd, ta_[i], ga_[i], t1, g1_[i], opt_.event_time_tolerance);
      const double td = 0.5 * (rb.ta + rb.tb);
      crossed_[i] = true;
      td_[i] = td;
      if (best < 0 || td < best_td) {
        best = i;
        best_td = td;
      }
    }
    if (best < 0) {  // no state event: accept the step as it is
      const double t_prev = t_;
      if constexpr (fast_rk) {
        gp_ = g0_;
        xp0_ = x_;
      }
      accept_plain(t1, at_stop);
      if constexpr (fast_rk) {
        if (opt_.newton_event_location) {
          const int fwd = crossing_after_step(t_prev, at_stop);
          if (fwd < 0) return fail_locate();
          if (fwd > 0) return fire_event(fwd_switch_, t_ev_);
        }
      }
      return true;
    }
    // exact refinement of the earliest dense root
    double te = 0.0;
    if (!refine_switch(best, t1, te, xe_)) return false;
    eval_g(te, xe_, ge_);
    for (int pass = 0; pass < nsw_; ++pass) {  // an exactly earlier crossing of another switch?
      bool changed = false;
      for (int j = 0; j < nsw_; ++j) {
        if (j == best || s0_[j] == 0 || events::sign_of(ge_[j]) == s0_[j]) continue;
        double tj = 0.0;
        if (!refine_switch_to(j, te, ge_[j], xe_, tj, xj_)) return false;
        if (tj < te - opt_.event_time_tolerance) {
          best = j;
          te = tj;
          xe_ = xj_;
          eval_g(te, xe_, ge_);
          changed = true;
        }
      }
      if (!changed) break;
    }
    return fire_event(best, te);
  }

  // The state event of switch `best` at (te, xe_) with switching values ge_ there (s0_: the
  // pre-crossing signs, the last step covers te).
  bool fire_event(int best, double te) {
    t_pred_ = ode::never;
    t_slopes_ = std::nan("");
    pred_clips_ = 0;
    if (!g_finite(ge_) || !xe_.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite at an event"));
      return false;
    }
    // the event
    emit_grid(te, false);
    t_ = te;
    x_ = xe_;
    obs_.sample(t_, x_, mode_, SampleKind::event_before);
    std::array<int, MS> handled{};
    int n_handled = 0;
    std::array<int, MS> order{};
    int n_order = 0;
    order[static_cast<std::size_t>(n_order++)] = best;
    for (int j = 0; j < nsw_; ++j)
      if (j != best && s0_[j] != 0 && events::sign_of(ge_[j]) != s0_[j] && n_order < MS)
        order[static_cast<std::size_t>(n_order++)] = j;
    bool terminate = false;
    std::string term_name;
    for (int q = 0; q < n_order; ++q) {
      const int j = order[q];
      const Mode before = mode_;
      EventRecord e;
      e.t = t_;
      e.source = EventSource::state_event;
      e.switch_index = j;
      e.direction = -s0_[j];
      e.action = sys_.on_switch(j, e.direction, t_, x_.data(), mode_);
      ++result_.events;
      ++result_.state_events;
      handled[static_cast<std::size_t>(n_handled++)] = j;
      obs_.event(e);
      if (e.action.terminate) {
        terminate = true;
        term_name = ode::event_text(sys_, e.action, false).name;
        break;
      }
      if (std::memcmp(static_cast<const void*>(&before), static_cast<const void*>(&mode_),
                      sizeof(Mode)) != 0)
        break;  // indices of the remaining switches may mean something else now
    }
    obs_.sample(t_, x_, mode_, SampleKind::event_after);
    if (terminate) {
      finish(PropagationStatus::terminated, msg(fmt::format("terminated by event '{}'", term_name)));
      return false;
    }
    if (!x_.allFinite()) {
      finish(PropagationStatus::non_finite, msg("state not finite after event"));
      return false;
    }
    st_.reset(t_, x_, h_restart());
    if (!rebase()) {
      finish(PropagationStatus::non_finite, msg("switching function not finite"));
      return false;
    }
    for (int q = 0; q < n_handled; ++q)
      if (handled[q] < nsw_) s0_[handled[q]] = 0;
    if constexpr (fast_rk) predict_after_event(true);
    return true;
  }

  // refine switch i over [ta_i, t1] (end state x_new_) starting from its dense root
  bool refine_switch(int i, double t1, double& te, State& xe) {
    int fast = 0;
    if constexpr (fast_rk) {
      // Dense root within the trusted hop length of the step end (a step that ended at a
      // predicted crossing and overshot it slightly): Newton from the end point, whose state
      // and slope the step has computed anyway — no re-step.
      const double h = t1 - t_;
      if (opt_.newton_event_location && t1 - td_[i] <= hop_fraction * h)
        fast = newton_from(i, t1, x_new_, st_.last_end_slope(), h, ta_[i],
                           std::min(t1 + 2.0 * hop_fraction * h, std::min(t_te_, opt_.t_end)), te,
                           xe);
    }
    if (fast == 0) fast = refine_fast(i, ta_[i], t1, td_[i], te, xe);
    if (fast > 0) return true;
    if (fast < 0) return fail_locate();
    double ga = ga_[i];
    if (ta_[i] != t_) {  // reference point from the dense output: make it exact if possible
      if (st_.state_at(sys_, mode_, ta_[i], xr_) == StepStatus::ok) {
        eval_g(ta_[i], xr_, gr_);
        if (events::sign_of(gr_[i]) == s0_[i]) ga = gr_[i];
      }
    }
    if (!refine(i, ta_[i], ga, t1, g1_[i], x_new_, td_[i], te, xe)) return fail_locate();
    return true;
  }

  // refine switch j over [ta_j, tb] where its exact value at tb is gb (state xb)
  bool refine_switch_to(int j, double tb, double gb, const State& xb, double& tj, State& xj) {
    const double guess = crossed_[j] && td_[j] < tb ? td_[j] : 0.5 * (ta_[j] + tb);
    const int fast = refine_fast(j, ta_[j], tb, guess, tj, xj);
    if (fast > 0) return true;
    if (fast < 0) return fail_locate();
    if (!refine(j, ta_[j], ga_[j], tb, gb, xb, guess, tj, xj)) return fail_locate();
    return true;
  }

  bool fail_locate() {
    finish(PropagationStatus::non_finite, msg("non-finite value while locating an event"));
    return false;
  }

  // ---- fast event location (explicit RK steppers) ----
  // state_at() costs a full re-step (stages − 1 RHS calls) per trial point; root finding on it
  // alone took ~3–4 trials per event. Instead, Newton on the trajectory from an exact base point:
  // the end of a step that ended near the crossing (predicted, crossing_after_step(); no RHS
  // call for the base) or, for a step straddling a crossing farther inside, refine_fast():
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
  // Result: 12 + 3 RHS calls per event located from a re-step, ~0–5 from a step end, instead of
  // ~40. Anything unusual
  // (guess outside the step, flat or non-finite g, correction too large) returns 0 and the
  // caller falls back to bracket_root() on state_at(), the slower path. Steppers
  // whose state_at() is cheap (TSI: its Taylor polynomial; no `stages`) always use that path.
  static constexpr bool costly_state_at = requires { St::stages; };
  // Longest RK4 hop of the Newton location, as a fraction of the step h it starts from. The
  // hop's local error is ~|x|(d/T)^5/120 for a solution with time scale T, while the step's own
  // is ~|x|·rtol with h/T ≈ rtol^(1/8) for an 8(7) pair (0.056 at 1e-10, 0.032 at 1e-12): at
  // d = 0.01·h that is 5e-19·|x| (1e-10) and 3e-20·|x| (1e-12), far below the step's error
  // for rtol ≥ 1e-15; a smaller limit makes a prediction that lands just short of a crossing
  // cost another full step.
  static constexpr double hop_fraction = 1e-2;
  // ... and the RK steppers expose the slopes at both ends of their last step.
  static constexpr bool fast_rk =
      costly_state_at && requires(St& s, const Sys& sys, const Mode& m, const State& x) {
        s.last_end_slope();
        s.last_start_slope();
        s.seed_slope(0.0, x, m, x);
      };

  // Slopes of all g along the trajectory at (t, x) with ẋ = f and g(t, x) = g: forward
  // differences along f (one switching evaluation; O(eps·g̈) is ample for a prediction — the
  // Newton steps use central differences, base_point()).
  void slopes_at(double t, const State& x, const State& f, const G& g, double eps, G& out) {
    xs_ = x + eps * f;
    eval_g(t + eps, xs_, gr_);
    for (int i = 0; i < nsw_; ++i) out[i] = (gr_[i] - g[i]) / eps;
  }

  // After a step [t_prev, t_] without a sign change (accept_plain() done: x_, g0_, s0_ are the
  // step end; gp_/xp0_ the step start). Two cheap ways to avoid the straddling step + re-step:
  // * the crossing is just ahead: Newton from the step end (its state and slope are exact,
  //   hops ≤ hop_fraction·h) — returns 1 with the event in (fwd_switch_, t_ev_, xe_, ge_);
  // * otherwise a crossing predicted inside the next step, from the cubic Hermite of each g over
  //   the step (values and trajectory slopes at both ends) extrapolated over the next step's
  //   proposal, sets t_pred_: the next step ends there (then one of the two Newton paths from
  //   its end locates the event). At most 3 consecutive steps are shortened by predictions that
  //   did not lead to an event (a g approaching 0 tangentially).
  // 0: nothing to do; −1: the state became non-finite.
  int crossing_after_step(double t_prev, bool at_stop) {
    const bool was_clip = pred_clip_;
    pred_clip_ = false;
    const double h = t_ - t_prev;
    if (at_stop || nsw_ == 0 || !(h > 0.0)) return 0;
    const double tol = opt_.event_time_tolerance, eps = 1e-5 * h, d_fwd = hop_fraction * h;
    const State& f1 = st_.last_end_slope();
    // the slopes at the step start: those computed at the previous step's end, if this step
    // continued from there (no event in between)
    const bool have_start_slopes = t_slopes_ == t_prev;
    if (have_start_slopes) gd0_ = gd1_;
    slopes_at(t_, x_, f1, g0_, eps, gd1_);
    t_slopes_ = t_;
    int best = -1;
    double best_d = 0.0;
    for (int i = 0; i < nsw_; ++i) {
      if (s0_[i] == 0 || !(gd1_[i] != 0.0)) continue;
      const double d = -g0_[i] / gd1_[i];
      if (d > 0.0 && (best < 0 || d < best_d)) best = i, best_d = d;
    }
    // the hops stay before the next time event / t_end (handled first); output samples in the
    // hop come from the last step (sample_state: valid slightly beyond its end), so the output
    // grid never changes how the event is located
    const double t_hi = std::min(t_ + 2.0 * d_fwd, std::min(t_te_, opt_.t_end));
    if (best >= 0 && best_d <= d_fwd) {
      double te = 0.0;
      const int r = newton_from(best, t_, x_, f1, h, t_, t_hi, te, xe_);
      if (r < 0) return -1;
      if (r > 0) {
        eval_g(te, xe_, ge_);
        for (int j = 0; j < nsw_; ++j)  // another switch crossed as well: the next step sorts it out
          if (j != best && s0_[j] != 0 && events::sign_of(ge_[j]) != s0_[j]) return 0;
        fwd_switch_ = best;
        t_ev_ = te;
        return 1;
      }
    }
    pred_clips_ = was_clip ? pred_clips_ + 1 : 0;
    if (pred_clips_ >= 3) return 0;
    double horizon = std::min(std::min(t_te_, opt_.t_end) - t_, h_restart());
    if (!(horizon > 16.0 * tol)) return 0;
    if (!have_start_slopes) slopes_at(t_prev, xp0_, st_.last_start_slope(), gp_, eps, gd0_);
    const double smax = 1.0 + horizon / h;
    double best_t = ode::never;
    for (int i = 0; i < nsw_; ++i) {
      if (s0_[i] == 0) continue;
      // cubic Hermite in θ = (τ − t_prev)/h: p(0) = g(t_prev), p(1) = g(t_), p' = h·ġ
      const double p0 = gp_[i], p1 = g0_[i], m0 = h * gd0_[i], m1 = h * gd1_[i];
      if (!std::isfinite(p0 + p1 + m0 + m1)) continue;
      auto p = [&](double th) {
        const double t2 = th * th, t3 = t2 * th;
        return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * p1 +
               (t3 - t2) * m1;
      };
      // far from a crossing (linear estimate from the step end beyond two proposals, and the
      // cubic keeps its sign at the horizon): no scan
      const double d_lin = -p1 / gd1_[i];
      if (!(d_lin > 0.0 && d_lin < 2.0 * horizon) && events::sign_of(p(smax)) == s0_[i]) continue;
      constexpr int pieces = 8;
      double lo = 1.0;
      for (int k = 1; k <= pieces; ++k) {
        const double hi = 1.0 + (smax - 1.0) * k / pieces;
        if (events::sign_of(p(hi)) == s0_[i]) {
          lo = hi;
          continue;
        }
        // p(a) pre-crossing sign, p(b) not; bisection to 1e-6·h only: the extrapolation itself
        // is good to ~1e-3·h, the Newton location from the step end does the rest
        double a = lo, b = hi;
        for (int it = 0; it < 60 && (b - a) > 1e-6; ++it) {
          const double c = 0.5 * (a + b);
          (events::sign_of(p(c)) == s0_[i] ? a : b) = c;
        }
        best_t = std::min(best_t, t_prev + 0.5 * (a + b) * h);
        break;
      }
    }
    if (best_t > t_ + 16.0 * tol) t_pred_ = best_t;
    return 0;
  }

  // After an event (the new mode's switches and signs are set by rebase()): the first step has
  // no history for the cubic prediction, so a crossing inside it would cost the straddling step
  // and a re-step. Linear prediction from g and its trajectory slope at the event point instead,
  // with f there computed here and handed to the stepper as its k1 (no extra RHS call when the
  // stepper was reset; `fresh` = false: the k1 cache is still valid and is used as it is).
  void predict_after_event(bool fresh) {
    t_pred_ = ode::never;
    t_slopes_ = std::nan("");
    if (!opt_.newton_event_location || nsw_ == 0) return;
    if (fresh) {
      sys_.rhs(t_, x_.data(), fe_.data(), mode_);
      ++driver_rhs_;
      st_.seed_slope(t_, x_, mode_, fe_);
    } else {
      fe_ = st_.last_end_slope();
    }
    if (!fe_.allFinite()) return;
    const double tol = opt_.event_time_tolerance;
    const double horizon = std::min(std::min(t_te_, opt_.t_end) - t_, h_restart());
    if (!(horizon > 16.0 * tol)) return;
    const double eps = 1e-5 * horizon, dq = 1e-3 * horizon;
    slopes_at(t_, x_, fe_, g0_, eps, gd1_);
    t_slopes_ = t_;  // the next step starts here with k1 = fe_: its start slopes
    // no g heading for 0 within two proposals (linear estimate): no prediction, no RHS call
    bool near = false;
    for (int i = 0; i < nsw_; ++i) {
      const double d = -g0_[i] / gd1_[i];
      near = near || (d > 0.0 && d < 2.0 * horizon);
    }
    if (!near) return;
    // curvature of each g along the trajectory: slopes again at an Euler point dq ahead (one RHS
    // call). A linear prediction overshot the accelerating Mach/altitude crossings of V2 by
    // 10–15% of the step (each overshoot beyond the Newton hop range costs a re-step).
    xq_ = x_ + dq * fe_;
    sys_.rhs(t_ + dq, xq_.data(), fm_.data(), mode_);
    ++driver_rhs_;
    if (!fm_.allFinite()) return;
    eval_g(t_ + dq, xq_, gq_);
    slopes_at(t_ + dq, xq_, fm_, gq_, eps, gd0_);
    double best_t = ode::never;
    for (int i = 0; i < nsw_; ++i) {
      // A switch just handled has no reference sign yet (s0_ = 0), but after a mode change its
      // g may measure the next boundary: predicted as well when its root is not the event's.
      const double g = g0_[i], g1 = gd1_[i], g2 = (gd0_[i] - gd1_[i]) / dq;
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
      if (d > 16.0 * tol && d < horizon) best_t = std::min(best_t, t_ + d);
    }
    t_pred_ = best_t;
  }

  // x(τ1 + d) from (τ1, x1, f1) by the explicit midpoint rule (one RHS call) — or, for
  // |d| ≤ 1e-7·h (h: the step the base lies in; typically the tol/4 bracket hops after Newton
  // has converged), by the Euler step x1 + d·f1 (no RHS call): its local error d²|ẍ|/2 is
  // ~1e-14·(h/T)²·|x| for a solution with time scale T, below any step's own error.
  void mini_step(double tau1, double d, State& out) {
    if (std::abs(d) <= 1e-7 * h_newton_) {
      out = x1_ + d * f1_;
      return;
    }
    xm_ = x1_ + (0.5 * d) * f1_;
    sys_.rhs(tau1 + 0.5 * d, xm_.data(), fm_.data(), mode_);
    ++driver_rhs_;
    out = x1_ + d * fm_;
  }

  // At the base point (τ1, x1_): g_i, f1_ = f(τ1, x1) (one RHS call) and the slope of g_i along
  // the trajectory by a central difference along f1 (the O(ε²) position terms cancel).
  bool base_point(int i, double tau1, double h, double& g1, double& slope, bool with_rhs) {
    eval_g(tau1, x1_, gr_);
    g1 = gr_[i];
    if (with_rhs) {
      sys_.rhs(tau1, x1_.data(), f1_.data(), mode_);
      ++driver_rhs_;
    }
    if (!std::isfinite(g1) || !f1_.allFinite()) return false;
    const double eps = 1e-5 * h;
    xs_ = x1_ + eps * f1_;
    eval_g(tau1 + eps, xs_, gr_);
    const double gp = gr_[i];
    xs_ = x1_ - eps * f1_;
    eval_g(tau1 - eps, xs_, gr_);
    slope = (gp - gr_[i]) / (2.0 * eps);
    return std::isfinite(slope) && slope != 0.0;
  }

  // x(τ1 + d) from (τ1, x1, f1) by the classical RK4 step (three RHS calls).
  void rk4_step(double tau1, double d, State& out) {
    xm_ = x1_ + (0.5 * d) * f1_;
    sys_.rhs(tau1 + 0.5 * d, xm_.data(), fm_.data(), mode_);
    xq_ = x1_ + (0.5 * d) * fm_;
    out = f1_ + 2.0 * fm_;
    sys_.rhs(tau1 + 0.5 * d, xq_.data(), fm_.data(), mode_);
    xm_ = x1_ + d * fm_;
    out += 2.0 * fm_;
    sys_.rhs(tau1 + d, xm_.data(), fm_.data(), mode_);
    driver_rhs_ += 3;
    out = x1_ + (d / 6.0) * (out + fm_);
  }

  // 1: located (te, xe: post-crossing end of a verified bracket ≤ tol); 0: use the fallback;
  // −1: the state became non-finite.
  int refine_fast(int i, double ta, double tb, double guess, double& te, State& xe) {
    if constexpr (!costly_state_at) {
      (void)i, (void)ta, (void)tb, (void)guess, (void)te, (void)xe;
      return 0;
    } else {
      if (!opt_.newton_event_location) return 0;
      const double tol = opt_.event_time_tolerance;
      const double h = tb - t_;
      if (!(guess > ta && guess < tb) || !(tol > 0.0) || !(h > 4.0 * tol)) return 0;
      if (st_.state_at(sys_, mode_, guess, x1_) != StepStatus::ok) return -1;
      sys_.rhs(guess, x1_.data(), f1_.data(), mode_);
      ++driver_rhs_;
      return newton(i, guess, h, ta, tb, te, xe);
    }
  }

  // Newton from a base point the last step has computed exactly (its end t1: state x1, slope
  // f1), limits [ta, tb] for the hops. Same result codes as refine_fast().
  int newton_from(int i, double t1, const State& x1, const State& f1, double h, double ta,
                  double tb, double& te, State& xe) {
    x1_ = x1;
    f1_ = f1;
    return newton(i, t1, h, ta, tb, te, xe);
  }

  // Newton on the trajectory from the base (τ1, x1_, f1_ = f(τ1, x1_)), hops ≤ hop_fraction·h inside
  // (ta, tb).
  int newton(int i, double tau1, double h, double ta, double tb, double& te, State& xe) {
    h_newton_ = h;
    {
      const double tol = opt_.event_time_tolerance;
      double g1 = 0.0, slope = 0.0;
      if (!f1_.allFinite() || !base_point(i, tau1, h, g1, slope, false)) return 0;
      const double d_mid = 1e-5 * h, d_rk4 = hop_fraction * h;
      const int s_pre = s0_[i];
      double tr = tau1 - g1 / slope;
      for (int round = 0; round < 5; ++round) {
        const double tp = tr + 0.25 * tol, tm = tr - 0.25 * tol;
        if (!(tm > ta && tp < tb)) return 0;
        if (!(std::abs(tr - tau1) <= d_mid)) {
          // Newton correction too long for the midpoint rule: move the base point there by one
          // classical RK4 step (3 RHS calls, k1 = f1; local error O(d⁵·x⁽⁵⁾)) and iterate.
          if (!(std::abs(tr - tau1) <= d_rk4)) return 0;
          rk4_step(tau1, tr - tau1, xp_);
          x1_ = xp_;
          tau1 = tr;
          if (!base_point(i, tau1, h, g1, slope, true)) return 0;
          tr = tau1 - g1 / slope;
          continue;
        }
        mini_step(tau1, tp - tau1, xp_);
        eval_g(tp, xp_, gr_);
        const double g_post = gr_[i];
        if (!std::isfinite(g_post)) return 0;
        double g_pre = 0.0;
        if (events::sign_of(g_post) != s_pre) {
          mini_step(tau1, tm - tau1, xq_);
          eval_g(tm, xq_, gr_);
          g_pre = gr_[i];
          if (!std::isfinite(g_pre)) return 0;
          if (events::sign_of(g_pre) == s_pre) {  // verified bracket [tm, tp], width tol/2
            if (!xp_.allFinite()) return -1;
            te = tp;
            xe = xp_;
            return 1;
          }
        }
        // Newton missed (g resolved only to its round-off, or the midpoint trajectory's root
        // differs from the Newton estimate): bracket_root() on the midpoint trajectory from
        // (τ1, x1) — one RHS call per trial instead of stages − 1. The bracket is found by
        // stepping outward from the failed end by doubling steps.
        const bool root_after = events::sign_of(g_post) == s_pre;
        if (!root_after) xp_ = xq_;  // the post-crossing end is tm (state xq_)
        double lo = root_after ? tp : 0.0, glo = g_post, hi = root_after ? 0.0 : tm, ghi = g_pre;
        double step = std::max(2.0 * std::abs((root_after ? g_post : g_pre) / slope), tol);
        bool found = false;
        for (int k = 0; k < 20 && !found; ++k, step *= 2.0) {
          const double tk = root_after ? lo + step : hi - step;
          if (!(tk > ta && tk < tb) || !(std::abs(tk - tau1) <= d_mid)) return 0;
          mini_step(tau1, tk - tau1, xq_);
          eval_g(tk, xq_, gr_);
          const double gk = gr_[i];
          if (!std::isfinite(gk)) return 0;
          const bool pre = events::sign_of(gk) == s_pre;
          if (root_after) {
            if (pre) lo = tk, glo = gk;
            else hi = tk, ghi = gk, xp_ = xq_, found = true;
          } else {
            if (pre) lo = tk, glo = gk, found = true;
            else hi = tk, ghi = gk, xp_ = xq_;
          }
        }
        if (!found) return 0;
        auto gm = [&](double tau) {
          mini_step(tau1, tau - tau1, xq_);
          eval_g(tau, xq_, gr_);
          return gr_[i];
        };
        auto on_post = [&](double) { xp_ = xq_; };
        const events::RootBracket rb = events::bracket_root(gm, lo, glo, hi, ghi, tol, tr, on_post, 60);
        if (!rb.finite || !rb.converged) return 0;
        if (!xp_.allFinite()) return -1;
        te = rb.tb;
        xe = xp_;
        return 1;
      }
      return 0;
    }
  }

  const Sys& sys_;
  St& st_;
  const PropagateOptions& opt_;
  Obs& obs_;
  PropagationResult<Sys> result_;
  IntegratorCounters c0_;

  double t0_ = 0.0, t_ = 0.0, t_te_ = ode::never, h_ref_ = 0.0;
  std::int64_t k_grid_ = 1;
  std::size_t i_times_ = 0;  // next of PropagateOptions::sample_times
  State x_ = State::Zero(), x_new_ = State::Zero(), xs_ = State::Zero(), xr_ = State::Zero(),
        xe_ = State::Zero(), xj_ = State::Zero(), x1_ = State::Zero(), f1_ = State::Zero(),
        xm_ = State::Zero(), fm_ = State::Zero(), xp_ = State::Zero(), xq_ = State::Zero();
  std::int64_t driver_rhs_ = 0;    // RHS calls made by the driver itself (fast event location)
  std::int64_t sample_rhs_ = 0;    // stepper RHS calls made for output samples only
  // crossing prediction (crossing_after_step())
  State xp0_ = State::Zero(), fe_ = State::Zero();
  G gp_{}, gq_{}, gd0_{}, gd1_{};
  double t_pred_ = ode::never, t_ev_ = 0.0;
  double t_slopes_ = std::nan("");  // time of the slopes in gd1_ (NaN: none valid)
  double h_newton_ = 0.0;           // step size of the current Newton location (mini_step)
  bool pred_clip_ = false;
  int pred_clips_ = 0, fwd_switch_ = -1;
  Mode mode_{};
  int nsw_ = 0;
  G g0_{}, g1_{}, gr_{}, ge_{}, ga_{}, ta_{}, td_{};
  std::array<int, MS> s0_{};
  std::array<bool, MS> crossed_{};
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
