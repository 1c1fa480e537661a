#pragma once
// The public types of the propagation driver (integrators/propagate.hpp): options, status,
// result, event records and the observer / stepper concepts it is written against.
#include <Eigen/Core>
#include <atomic>
#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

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
  // bracket, ~2–8 RHS calls per event when the prediction lands (rk/event_predictor.hpp).
  // Results differ from the bracket_root() path by the integrator's truncation level (a
  // different step sequence), not by the event tolerance.
  bool newton_event_location = true;
};

enum class SampleKind { start, grid, event_before, event_after, end };
// What bounded the step the driver offered the stepper (h_max): the next time event, the end
// time, or a state-event crossing predicted from the previous step (rk/event_predictor.hpp).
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

}  // namespace trajopt::integrators
