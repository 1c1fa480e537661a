#pragma once
// One propagation of a system with the scenario's integrator, recorded for the result files:
// trajectory rows on the output grid and at every event instant, event rows, the final state,
// counters and CPU time. Numerical trouble is reported in `status`/`message`, never thrown.
#include <Eigen/Core>
#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <ctime>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/sensitivity.hpp"
#include "mission/stepper_factory.hpp"
#include "mission/trajectory_rows.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct PropagationReport {
  std::vector<output::TrajectoryRow> trajectory;
  std::vector<output::EventRow> events;
  std::vector<output::StepRow> steps;  // only when asked for (run_propagation's record_steps)
  output::TrajectoryRow final_state;
  integrators::PropagationStatus status = integrators::PropagationStatus::ok;
  std::string message;
  integrators::IntegratorCounters counters;
  std::int64_t event_count = 0;
  double final_time_s = 0;
  std::vector<double> final_x;  // raw final state (after any terminal jump)
  std::vector<double> pre_event_x;  // raw state just before the last event (e.g. insertion burn)
  double cpu_s = 0;
  bool success() const {
    return status == integrators::PropagationStatus::ok ||
           status == integrators::PropagationStatus::terminated;
  }
};

// CPU time of the calling thread [s].
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// CPU time of the whole process, all threads [s] (optimisations run MBH chains on threads).
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Every number of a trajectory row is finite (mass NaN: a system without a mass state).
inline bool finite_row(const output::TrajectoryRow& r) {
  if (std::isinf(r.mass_kg)) return false;
  for (double v : {r.t_s, r.x_m, r.y_m, r.z_m, r.vx_mps, r.vy_mps, r.vz_mps, r.altitude_m, r.latitude_deg,
                   r.longitude_deg, r.ground_speed_mps, r.flight_path_angle_deg, r.heading_deg, r.mach,
                   r.dynamic_pressure_pa, r.drag_n, r.thrust_n})
    if (!std::isfinite(v)) return false;
  return true;
}

namespace detail {

// A system that says what is already under way at the start (ode/ascent.hpp: stage-1 ignition
// on the pad) gets those as the first rows of events.csv.
template <class Sys>
concept HasStartEvents = requires(const Sys& s, double t, const typename Sys::Mode& m) { s.start_events(t, m); };

// A system with an outcome type (ode/ascent_outcome.hpp) has it filled during the propagation:
// observe_point at every accepted point (step starts, the states just before and after each
// event, start and end; never an output sample) and observe_event with each event's action.
template <class Sys>
concept HasOutcome = requires(const Sys& s, double t, const double* x, const typename Sys::Mode& m,
                              typename Sys::Outcome& o, const ode::EventAction& a) {
  s.observe_point(t, x, m, true, o);
  s.observe_event(a, x, o);
};
struct NoOutcome {};
template <class Sys>
struct OutcomeOf {
  using type = NoOutcome;
};
template <HasOutcome Sys>
struct OutcomeOf<Sys> {
  using type = typename Sys::Outcome;
};

template <class Sys>
class Recorder {
 public:
  using State = Eigen::Matrix<double, Sys::N, 1>;
  using Mode = typename Sys::Mode;
  Recorder(const Sys& sys, PropagationReport& rep, bool record_rows, bool record_steps)
      : sys_(sys), rep_(rep), rows_(record_rows), steps_(record_steps) {}

  void step(double t, const State& x, const Mode& m, double h, double h_max, integrators::StepLimit limit) {
    if (trace_) trace_->step(t, x, m, h, h_max, limit);
    observe(t, x, m, true);
    if (!steps_) return;
    output::StepRow r;
    r.step = static_cast<long long>(rep_.steps.size()) + 1;
    r.t_s = t;
    r.step_size_s = h;
    r.h_max_s = h_max;
    r.phase = trajectory_row(sys_, t, x, m).phase;
    rep_.steps.push_back(std::move(r));
    limits_.push_back(limit);
  }

  // Each step's accepted length (to the next step's start, the last to the final time t_end) and
  // what ended it. The length differs from the step taken only where the driver located a state
  // event and moved the step's end onto it: shorter for a crossing inside the step, slightly
  // longer for a predicted or just-missed crossing found after it.
  void finish_steps(double t_end) {
    using L = integrators::StepLimit;
    auto& st = rep_.steps;
    for (std::size_t i = 0; i < st.size(); ++i) {
      output::StepRow& r = st[i];
      r.h_s = (i + 1 < st.size() ? st[i + 1].t_s : t_end) - r.t_s;
      const L limit = limits_[i];
      r.ended_by = r.h_s != r.step_size_s    ? "state_event"
                   : r.step_size_s < r.h_max_s ? "control"
                   : limit == L::time_event    ? "time_event"
                   : limit == L::state_event   ? "state_event"
                                               : "end";
    }
  }

  void sample(double t, const State& x, const Mode& m, integrators::SampleKind kind) {
    if (trace_) trace_->sample(t, x, m, kind);
    last_t_ = t;
    last_x_ = x;
    last_mode_ = m;
    using K = integrators::SampleKind;
    if constexpr (HasStartEvents<Sys>)
      if (kind == K::start)
        for (auto& [name, detail] : sys_.start_events(t, m)) rep_.events.push_back({t, name, detail});
    if (kind == K::event_before) rep_.pre_event_x.assign(x.data(), x.data() + Sys::N);
    if (kind != K::grid) observe(t, x, m, kind != K::start && kind != K::event_after);
    if (!rows_) return;
    if (kind == K::event_before) {
      before_ = trajectory_row(sys_, t, x, m);
      before_x_ = x;
      has_before_ = true;
      return;
    }
    if (kind == K::event_after && has_before_) {
      // Keep the pre-event row only where the event changed something visible (a state jump
      // such as staging, or a new phase), so every event instant appears once or twice.
      auto after = trajectory_row(sys_, t, x, m);
      if (before_x_ != x || before_.phase != after.phase) rep_.trajectory.push_back(before_);
      rep_.trajectory.push_back(std::move(after));
      has_before_ = false;
      return;
    }
    rep_.trajectory.push_back(trajectory_row(sys_, t, x, m));
  }

  // The event's text is made here, the detail only when asked for (event_details): an
  // optimiser's evaluation needs the names, never the formatted numbers.
  void event(const integrators::EventRecord& e) {
    if (trace_) trace_->event(e);
    if constexpr (HasOutcome<Sys>)
      if (outcome_) sys_.observe_event(e.action, rep_.pre_event_x.size() == Sys::N ? rep_.pre_event_x.data() : nullptr, *outcome_);
    if (!e.action.record) return;
    ode::EventText text = ode::event_text(sys_, e.action, details_);
    if (!text.name.empty()) rep_.events.push_back({e.t, std::move(text.name), std::move(text.detail)});
  }
  void set_event_details(bool on) { details_ = on; }
  // Also record every step and event for the sensitivity replay (integrators/sensitivity.hpp).
  void set_trace(integrators::Trace<Sys>* t) { trace_ = t; }
  void set_outcome(typename OutcomeOf<Sys>::type* o) { outcome_ = o; }

  double last_t_ = 0;
  State last_x_ = State::Zero();
  Mode last_mode_{};

 private:
  const Sys& sys_;
  PropagationReport& rep_;
  bool rows_;
  bool steps_;
  bool details_ = true;
  integrators::Trace<Sys>* trace_ = nullptr;
  typename OutcomeOf<Sys>::type* outcome_ = nullptr;
  void observe(double t, const State& x, const Mode& m, bool joined) {
    if constexpr (HasOutcome<Sys>)
      if (outcome_) sys_.observe_point(t, x.data(), m, joined, *outcome_);
  }
  std::vector<integrators::StepLimit> limits_;  // per recorded step: what bounded h_max
  output::TrajectoryRow before_;
  State before_x_ = State::Zero();
  bool has_before_ = false;
};

}  // namespace detail

// Propagates `sys` from (t0, x0) to `t_end` (or a terminal event). record_rows = false skips the
// trajectory table (optimiser evaluations): only the final state and the events are kept.
// sample_times: extra trajectory rows (output.times_s) beside the sample_step_s grid.
// record_steps: one row per step in PropagationReport::steps (steps.csv, output.steps).
// stop, progress: integrators::PropagateOptions::stop / ::progress (polled before every step,
// called with the time every few thousand steps). event_details = false: events.csv names only,
// no detail text (an optimiser's evaluations). trace: also records every step and event there.
// outcome: filled during the propagation where the system has an outcome type (HasOutcome).
template <ode::HybridSystem Sys>
PropagationReport run_propagation(const Sys& sys, const scenario::Integrator& integrator,
                                  double t0, const Eigen::Matrix<double, Sys::N, 1>& x0,
                                  double t_end, double sample_step_s, bool record_rows = true,
                                  std::span<const double> sample_times = {}, bool record_steps = false,
                                  const std::atomic<bool>* stop = nullptr,
                                  std::function<void(double)> progress = {}, bool event_details = true,
                                  integrators::Trace<Sys>* trace = nullptr,
                                  typename detail::OutcomeOf<Sys>::type* outcome = nullptr) {
  PropagationReport rep;
  detail::Recorder<Sys> rec(sys, rep, record_rows, record_steps);
  rec.set_event_details(event_details);
  rec.set_trace(trace);
  rec.set_outcome(outcome);
  integrators::PropagateOptions opt;
  opt.t_end = t_end;
  opt.sample_step_s = record_rows ? sample_step_s : 0.0;
  if (record_rows) opt.sample_times = sample_times;
  opt.max_steps = integrator.max_steps;
  opt.initial_step_s = integrator.initial_step_s;
  opt.stop = stop;
  opt.progress = std::move(progress);
  const double c0 = thread_cpu_seconds();
  auto result = with_stepper<Sys>(integrator, [&](auto& stepper) {
    return integrators::propagate(sys, stepper, t0, x0, opt, rec);
  });
  rep.cpu_s = thread_cpu_seconds() - c0;
  rec.finish_steps(result.t);
  rep.status = result.status;
  rep.message = result.message;
  rep.counters = result.counters;
  rep.event_count = result.events;
  rep.final_time_s = result.t;
  rep.final_x.assign(result.x.data(), result.x.data() + Sys::N);
  rep.final_state = trajectory_row(sys, result.t, result.x, result.mode);
  if (rep.success() && !finite_row(rep.final_state)) {
    // a finite state whose derived columns are not (e.g. |r| overflows): never a silent inf/NaN
    rep.status = integrators::PropagationStatus::non_finite;
    rep.message = fmt::format("derived output not finite at t = {} s (altitude {}, latitude {})", result.t,
                              rep.final_state.altitude_m, rep.final_state.latitude_deg);
  }
  if (record_rows && (rep.trajectory.empty() || rep.trajectory.back().t_s != result.t ||
                      !rep.success()))
    rep.trajectory.push_back(rep.final_state);  // a failed run still shows where it stopped
  return rep;
}

}  // namespace trajopt::mission
