// Event-aware propagation: state events located against analytic crossing times, time events
// landed on exactly (no step straddles one), state jumps, termination, no re-triggering,
// sampling, and the driver's genericity over the Stepper contract (a spy wrapper).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "integrators/events.hpp"
#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"

namespace trajopt::integrators::rk {
namespace {

using testsys::BouncingBall;
using testsys::TimeJump;

using testsys::SwitchedOscillator;

template <class Sys>
struct Recorder {
  using State = Eigen::Matrix<double, Sys::N, 1>;
  struct Sample {
    double t;
    State x;
    SampleKind kind;
  };
  std::vector<Sample> samples;
  std::vector<EventRecord> events;
  void sample(double t, const State& x, const typename Sys::Mode&, SampleKind k) {
    samples.push_back({t, x, k});
  }
  void event(const EventRecord& e) { events.push_back(e); }
};

ToleranceSettings tight(double rtol) {
  ToleranceSettings t;
  t.rtol = rtol;
  t.atol_position_m = t.atol_velocity_mps = t.atol_other = rtol;
  return t;
}

template <class T>
void check_oscillator_crossings() {
  SwitchedOscillator sys;
  EmbeddedStepper<SwitchedOscillator, T> st(tight(1e-14));
  Recorder<SwitchedOscillator> rec;
  PropagateOptions opt;
  opt.t_end = 2.0 * std::numbers::pi + 0.5;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  // expected: v=0 at π, 2π; x=0 at π/2, 3π/2 (t = 0 is the start, not a crossing)
  std::vector<std::pair<int, double>> expected = {{0, 0.5 * std::numbers::pi},
                                                  {1, std::numbers::pi},
                                                  {0, 1.5 * std::numbers::pi},
                                                  {1, 2.0 * std::numbers::pi}};
  std::vector<EventRecord> got;
  for (const auto& e : rec.events)
    if (e.source == EventSource::state_event) got.push_back(e);
  ASSERT_EQ(got.size(), expected.size()) << T::name;
  EXPECT_EQ(r.state_events, 4);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].switch_index, expected[k].first);
    // located to 1e-12 s (integration error at rtol 1e-14 is far below that)
    EXPECT_NEAR(got[k].t, expected[k].second, 1e-12) << T::name << " event " << k;
    // direction: x falls through 0 at π/2 and rises at 3π/2; v rises at π, falls at 2π
    const int dir[] = {-1, +1, +1, -1};
    EXPECT_EQ(got[k].direction, dir[k]);
  }
}

// x' = x with a system that calls |x| > 1 impossible (its `diverged` member): the driver stops
// at the last good state with status diverged and the system's reason, at e^t = 1/x0.
struct Growth {
  static constexpr int N = 1;
  static constexpr int max_switches = 0;
  static constexpr std::array<ode::StateKind, N> state_kinds{ode::StateKind::other};
  using Mode = testsys::NoMode;
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode&) const {
    dx[0] = x[0];
  }
  int num_switches(const Mode&) const { return 0; }
  template <class S>
  void switching(const S&, const S*, const Mode&, S*) const {}
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode&) const { return {}; }
  std::string diverged(double, const double* x) const { return std::abs(x[0]) > 1.0 ? "beyond 1" : ""; }
};

TEST(Events, ADivergedStateIsANumericalFailure) {
  const Growth sys;
  EmbeddedStepper<Growth, RKF78> st;
  PropagateOptions opt;
  opt.t_end = 20.0;
  const Eigen::Matrix<double, 1, 1> x0(1e-3);
  const auto r = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(r.status, PropagationStatus::diverged) << r.message;
  EXPECT_TRUE(is_numerical_failure(r.status));
  EXPECT_NE(r.message.find("beyond 1"), std::string::npos) << r.message;
  EXPECT_LE(std::abs(r.x[0]), 1.0);  // the last good state
  EXPECT_LT(r.t, std::log(1e3));
  EXPECT_GT(r.t, 5.0);
}

TEST(Events, OscillatorCrossingsRKF45) { check_oscillator_crossings<RKF45>(); }
TEST(Events, OscillatorCrossingsRKF78) { check_oscillator_crossings<RKF78>(); }
TEST(Events, OscillatorCrossingsDOPRI87) { check_oscillator_crossings<DOPRI87>(); }

TEST(Events, OscillatorCrossingsFixedRK4) {
  SwitchedOscillator sys;
  FixedStepper<SwitchedOscillator> st(0.01);  // global error ~1e-10 here; location is exact on it
  Recorder<SwitchedOscillator> rec;
  PropagateOptions opt;
  opt.t_end = 2.0;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok);
  ASSERT_EQ(r.state_events, 1);
  EXPECT_NEAR(rec.events[0].t, 0.5 * std::numbers::pi, 1e-9);
}

// Bouncing ball: piecewise quadratic, integrated exactly by every method, so event times are
// limited only by the location tolerance.
template <class St>
void check_bounces(St& st, const char* name, bool newton = false) {
  BouncingBall sys;
  const double y0 = 10.0;
  Recorder<BouncingBall> rec;
  PropagateOptions opt;
  opt.newton_event_location = newton;
  opt.t_end = sys.bounce_time(y0, 6) + 0.05;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(y0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  // no re-triggering: exactly 6 bounces, all falling crossings (the ball leaves y = 0 upwards
  // right after each event without a spurious rising event)
  ASSERT_EQ(rec.events.size(), 7u) << name;  // 6 bounces + end_time
  for (int k = 0; k < 6; ++k) {
    const auto& e = rec.events[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.source, EventSource::state_event);
    EXPECT_EQ(e.direction, -1);
    EXPECT_NEAR(e.t, sys.bounce_time(y0, k + 1), 1e-12 * (k + 1)) << name << " bounce " << k + 1;
  }
  EXPECT_EQ(rec.events.back().source, EventSource::end_time);
  EXPECT_EQ(r.mode.bounces, 6);
  // the event samples: before (falling, y ≤ 0 within the tolerance) and after (rising)
  int n_before = 0, n_after = 0;
  for (const auto& s : rec.samples) {
    if (s.kind == SampleKind::event_before) {
      ++n_before;
      EXPECT_LE(s.x[0], 0.0);  // post-crossing side of the bracket
      EXPECT_GT(s.x[0], -20.0 * 1e-12);
      EXPECT_LT(s.x[1], 0.0);
    }
    if (s.kind == SampleKind::event_after) {
      ++n_after;
      EXPECT_GT(s.x[1], 0.0);
    }
  }
  EXPECT_EQ(n_before, 6);
  EXPECT_EQ(n_after, 6);
}

TEST(Events, BouncingBallAllSteppers) {
  {
    EmbeddedStepper<BouncingBall, RKF45> st(tight(1e-10));
    check_bounces(st, "rkf45");
  }
  {
    EmbeddedStepper<BouncingBall, RKF78> st(tight(1e-10));
    check_bounces(st, "rkf78");
  }
  {
    EmbeddedStepper<BouncingBall, DOPRI87> st(tight(1e-10));
    check_bounces(st, "dopri87");
  }
  {
    FixedStepper<BouncingBall> st(0.1);
    check_bounces(st, "rk4");
  }
}

TEST(Events, TerminatingEventStopsThere) {
  BouncingBall sys;
  sys.terminate_after = 3;
  EmbeddedStepper<BouncingBall, RKF78> st(tight(1e-12));
  Recorder<BouncingBall> rec;
  PropagateOptions opt;
  opt.t_end = 100.0;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(5.0, 0.0), opt, rec);
  EXPECT_EQ(r.status, PropagationStatus::terminated);
  EXPECT_TRUE(r.success());
  EXPECT_NEAR(r.t, sys.bounce_time(5.0, 3), 3e-12);
  EXPECT_EQ(r.events, 3);
  EXPECT_EQ(rec.samples.back().kind, SampleKind::event_after);
}

// Spy around any stepper: records every step interval (the driver must be generic over the
// contract; this is also how a TSI stepper would be driven).
template <class Inner>
struct SpyStepper {
  using State = typename Inner::State;
  Inner inner;
  std::vector<std::pair<double, double>> steps;  // (t, h_taken)
  void reset(double t0, const State& x0, double h0) { inner.reset(t0, x0, h0); }
  template <class Sys, class Mode>
  StepStatus step(const Sys& s, const Mode& m, double t, const State& x, double h_max, double& h,
                  State& xn) {
    const StepStatus st = inner.step(s, m, t, x, h_max, h, xn);
    EXPECT_LE(h, h_max);
    steps.emplace_back(t, h);
    return st;
  }
  void dense(double t, State& x) const { inner.dense(t, x); }
  template <class Sys, class Mode>
  StepStatus state_at(const Sys& s, const Mode& m, double t, State& x) {
    return inner.state_at(s, m, t, x);
  }
  const IntegratorCounters& counters() const { return inner.counters(); }
};

TEST(Events, TimeEventsAreLandedOnAndJumpTheState) {
  TimeJump sys;  // x' = 1, +10 at t = 1, 2, 3, ... (x = t + 10·floor t); x = 11.5 at t = 1.5
  sys.level = 11.5;  // (x jumps over it at t = 2: a jump is not a crossing)
  StepControl ctl;
  ctl.initial_step_s = 0.37;  // steps that would otherwise straddle the integers
  SpyStepper<EmbeddedStepper<TimeJump, RKF78>> st{EmbeddedStepper<TimeJump, RKF78>(tight(1e-12), ctl), {}};
  Recorder<TimeJump> rec;
  PropagateOptions opt;
  opt.t_end = 5.5;
  Eigen::Matrix<double, 1, 1> x0;
  x0[0] = 0.0;
  const auto r = propagate(sys, st, 0.0, x0, opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  EXPECT_EQ(r.t, 5.5);
  EXPECT_NEAR(r.x[0], 5.5 + 5 * 10.0, 1e-12);
  EXPECT_EQ(r.mode.jumps, 5);
  EXPECT_EQ(r.time_events, 5);
  EXPECT_EQ(r.state_events, 1);
  // no step straddles a time event: no integer strictly inside any (t, t + h)
  for (const auto& [t, h] : st.steps) {
    const double k = std::floor(t) + 1.0;
    EXPECT_FALSE(t + h > k + 1e-15 && k < 5.5) << "step [" << t << ", " << t + h << "]";
  }
  // events exactly at the integers, the level crossing at 1.5
  std::vector<double> te;
  for (const auto& e : rec.events)
    if (e.source == EventSource::time_event) te.push_back(e.t);
  ASSERT_EQ(te.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(te[static_cast<std::size_t>(k)], k + 1.0);
  for (const auto& e : rec.events)
    if (e.source == EventSource::state_event) {
      EXPECT_NEAR(e.t, 1.5, 1e-12);
    }
  // before/after samples show the jump
  for (std::size_t i = 0; i + 1 < rec.samples.size(); ++i)
    if (rec.samples[i].kind == SampleKind::event_before && rec.samples[i].t == 2.0) {
      EXPECT_NEAR(rec.samples[i].x[0], 12.0, 1e-12);
      EXPECT_EQ(rec.samples[i + 1].kind, SampleKind::event_after);
      EXPECT_NEAR(rec.samples[i + 1].x[0], 22.0, 1e-12);
    }
}

TEST(Events, FixedStepperLandsOnTimeEventsToo) {
  TimeJump sys;
  sys.period = 0.25;
  SpyStepper<FixedStepper<TimeJump>> st{FixedStepper<TimeJump>(0.1), {}};
  PropagateOptions opt;
  opt.t_end = 1.0;
  Eigen::Matrix<double, 1, 1> x0;
  x0[0] = 0.0;
  const auto r = propagate(sys, st, 0.0, x0, opt);
  ASSERT_EQ(r.status, PropagationStatus::ok);
  EXPECT_EQ(r.time_events, 4);  // 0.25, 0.5, 0.75 and 1.0 (coincides with t_end: handled first)
  for (const auto& [t, h] : st.steps) {
    const double k = (std::floor(t / 0.25 + 1e-9) + 1.0) * 0.25;
    EXPECT_LE(t + h, k + 1e-15);
  }
}

TEST(Events, SamplingGridFromDenseAndExact) {
  testsys::Oscillator sys;
  for (bool exact : {false, true}) {
    EmbeddedStepper<testsys::Oscillator, DOPRI87> st(tight(1e-12));
    Recorder<testsys::Oscillator> rec;
    PropagateOptions opt;
    opt.t_end = 10.0;
    opt.sample_step_s = 0.1;
    opt.exact_samples = exact;
    const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt, rec);
    ASSERT_EQ(r.status, PropagationStatus::ok);
    int n_grid = 0;
    double worst = 0.0;
    double prev = -1.0;
    for (const auto& s : rec.samples) {
      EXPECT_GE(s.t, prev);  // non-decreasing time
      prev = s.t;
      if (s.kind != SampleKind::grid) continue;
      ++n_grid;
      EXPECT_NEAR(s.t, 0.1 * n_grid, 1e-12);
      worst = std::max(worst, std::abs(s.x[0] - std::cos(s.t)));
    }
    EXPECT_EQ(n_grid, 99);  // 0.1 … 9.9; t = 0 and t = 10 are the start and end samples
    EXPECT_EQ(rec.samples.front().kind, SampleKind::start);
    EXPECT_EQ(rec.samples.back().kind, SampleKind::end);
    if (exact) {
      EXPECT_LT(worst, 1e-10);  // full method accuracy
    } else {
      // cubic Hermite: error ≤ h⁴/384·max|x⁗| per step (h ≤ ~1 s here)
      EXPECT_LT(worst, 1.0 / 384.0 * std::pow(1.5, 4));
      EXPECT_GT(worst, 1e-10);  // (really the interpolant, not re-steps)
    }
  }
}

struct NanSwitch : testsys::Oscillator {
  static constexpr int max_switches = 1;
  int num_switches(const Mode&) const { return 1; }
  template <class S>
  void switching(const S&, const S* x, const Mode&, S* g) const {
    g[0] = x[0] < 0.0 ? std::numeric_limits<double>::quiet_NaN() : x[0] + 1.0;
  }
};

TEST(Events, NonFiniteSwitchingFunctionIsReported) {
  NanSwitch sys;
  EmbeddedStepper<NanSwitch, RKF45> st(tight(1e-8));
  PropagateOptions opt;
  opt.t_end = 10.0;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  EXPECT_EQ(r.status, PropagationStatus::non_finite);
  EXPECT_LT(r.t, 0.5 * std::numbers::pi + 1e-9);
}

TEST(Events, MaxStepsIsReported) {
  testsys::Oscillator sys;
  FixedStepper<testsys::Oscillator> st(0.01);
  PropagateOptions opt;
  opt.t_end = 10.0;
  opt.max_steps = 50;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  EXPECT_EQ(r.status, PropagationStatus::max_steps);
  EXPECT_NEAR(r.t, 0.5, 1e-12);
  EXPECT_EQ(r.counters.steps, 50);
}

TEST(RootFinder, IllinoisBracketShrinksBelowTolerance) {
  // f(t) = t³ − 2: root 2^(1/3); bracket must end ≤ tol wide, signs preserved
  auto f = [](double t) { return t * t * t - 2.0; };
  const auto rb = events::bracket_root(f, 0.0, -2.0, 2.0, 6.0, 1e-13);
  EXPECT_TRUE(rb.converged);
  EXPECT_LE(rb.tb - rb.ta, 1e-13);
  EXPECT_LT(rb.fa, 0.0);
  EXPECT_GE(rb.fb, 0.0);  // post-crossing side (or an exact zero)
  EXPECT_NEAR(rb.tb, std::cbrt(2.0), 1e-13);
  EXPECT_LT(rb.evaluations, 20);
}

}  // namespace
}  // namespace trajopt::integrators::rk

namespace trajopt::integrators::rk {
namespace {

// Cost of event location (counts, not timings). Every step costs 13 RHS calls (RKF7(8), k1 from
// the previous step's end), every rejection 12, the start 1; each state event adds the restart
// k1 (1) and its location. The Newton location on the trajectory costs one re-step (12) plus a
// few single RHS calls; the previous root finding on state_at() alone took ~3–4 re-steps
// (~40 calls) per event.
TEST(EventCost, StateEventLocationCostsAboutOneReStep) {
  SwitchedOscillator sys;
  EmbeddedStepper<SwitchedOscillator, RKF78> st(tight(1e-12));
  PropagateOptions opt;
  opt.newton_event_location = true;
  opt.t_end = 10.0 * std::numbers::pi + 0.5;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  ASSERT_EQ(r.state_events, 20);
  const auto base = 1 + 13 * r.counters.steps + 12 * r.counters.rejected_steps;
  const double per_event = static_cast<double>(r.counters.rhs_evaluations - base) / 20.0;
  EXPECT_LE(per_event, 1 + 12 + 10) << "RHS calls per located event";
}

// A time event that changes neither the state nor the mode costs no RHS call: the k1 cache of
// the step that landed on it stays valid.
struct NoOpTicks : testsys::Oscillator {
  double next_time_event(double t, const Mode&) const { return std::floor(t) + 1.0; }
};
static_assert(ode::HybridSystem<NoOpTicks>);

TEST(EventCost, NoOpTimeEventsCostNoRhsCall) {
  NoOpTicks sys;
  EmbeddedStepper<NoOpTicks, RKF78> st(tight(1e-12));
  PropagateOptions opt;
  opt.t_end = 10.5;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  EXPECT_EQ(r.time_events, 10);
  EXPECT_EQ(r.counters.rhs_evaluations, 1 + 13 * r.counters.steps + 12 * r.counters.rejected_steps);
  EXPECT_NEAR(r.x[0], std::cos(10.5), 1e-10);
}

// The Newton location (opt-in) meets the same analytic crossing times as the default path:
// oscillator roots to 1e-12 s, bouncing-ball impacts to 1e-12·k, for every embedded pair.
template <class T>
void newton_oscillator() {
  SwitchedOscillator sys;
  EmbeddedStepper<SwitchedOscillator, T> st(tight(1e-14));
  Recorder<SwitchedOscillator> rec;
  PropagateOptions opt;
  opt.newton_event_location = true;
  opt.t_end = 6.0 * std::numbers::pi + 0.5;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  int k0 = 0, k1 = 1;
  for (const auto& e : rec.events) {
    if (e.source != EventSource::state_event) continue;
    const double root = e.switch_index == 0 ? 0.5 * std::numbers::pi + std::numbers::pi * k0++
                                            : std::numbers::pi * k1++;
    EXPECT_NEAR(e.t, root, 1e-12) << T::name << " switch " << e.switch_index;
  }
  EXPECT_EQ(r.state_events, 12);
}
TEST(EventNewton, OscillatorCrossingsAllPairs) {
  newton_oscillator<RKF45>();
  newton_oscillator<RKF78>();
  newton_oscillator<DOPRI87>();
}

TEST(EventNewton, BouncingBallImpactsWithoutRetriggering) {
  EmbeddedStepper<BouncingBall, RKF45> a(tight(1e-14));
  check_bounces(a, "RKF45 newton", true);
  EmbeddedStepper<BouncingBall, RKF78> b(tight(1e-14));
  check_bounces(b, "RKF78 newton", true);
  EmbeddedStepper<BouncingBall, DOPRI87> c(tight(1e-14));
  check_bounces(c, "DOPRI87 newton", true);
}

}  // namespace
}  // namespace trajopt::integrators::rk
