// The default state-event location of the driver for explicit RK steppers (crossings predicted
// so that a step ends near them, Newton on the trajectory from the step end): event times and
// states against independent references, and its cost in RHS calls (counts, not timings).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/systems.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt::integrators::rk {
namespace {

using testsys::SwitchedOscillator;

struct EventTimes {
  std::vector<EventRecord> events;
  template <class X, class M>
  void sample(double, const X&, const M&, SampleKind) {}
  void event(const EventRecord& e) {
    if (e.source == EventSource::state_event) events.push_back(e);
  }
};

ToleranceSettings tight(double rtol) {
  ToleranceSettings t;
  t.rtol = rtol;
  t.atol_position_m = t.atol_velocity_mps = t.atol_other = rtol;
  return t;
}

// 20 crossings located to 1e-12 s (analytic roots; rtol 1e-14 so that the integration error
// over 10π stays below that) with the prediction path. Its cost: every step 13 RHS calls (k1
// from the previous step's end), every rejection 12, the start 1; what a located event adds on
// top is the restart k1 (1; seeded into the stepper, not evaluated twice) plus the Newton hops
// (an RK4 hop: 3, the two midpoint hops of the bracket: 2). The previous default
// (bracket_root() on state_at() re-steps) cost ~40–60 per event, the Newton path without
// prediction 1 + 12 + ~5 (a re-step of the straddling step): the bound asks for less than one
// re-step per event on average.
TEST(EventPrediction, OscillatorRootsAndCost) {
  SwitchedOscillator sys;
  EmbeddedStepper<SwitchedOscillator, RKF78> st(tight(1e-14));
  EventTimes rec;
  PropagateOptions opt;
  ASSERT_TRUE(opt.newton_event_location);  // the default
  opt.t_end = 10.0 * std::numbers::pi + 0.5;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(1.0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  ASSERT_EQ(r.state_events, 20);
  int k0 = 0, k1 = 1;
  for (const auto& e : rec.events) {
    const double root = e.switch_index == 0 ? 0.5 * std::numbers::pi + std::numbers::pi * k0++
                                            : std::numbers::pi * k1++;
    EXPECT_NEAR(e.t, root, 1e-12) << "switch " << e.switch_index;
  }
  const auto base = 1 + 13 * r.counters.steps + 12 * r.counters.rejected_steps;
  const double per_event = static_cast<double>(r.counters.rhs_evaluations - base) / 20.0;
  RecordProperty("rhs_per_event", std::to_string(per_event));
  EXPECT_LT(per_event, 12.0) << "RHS calls per located event";
  EXPECT_NEAR(r.x[0], std::cos(opt.t_end), 1e-10);
}

// A body accelerating through the levels x = 1, 2, …, 12 with a piecewise constant acceleration
// a_k = 1 + 0.5·k after the k-th level (the mode changes the derivative at every event, like a
// C_D section of V2; g = x − (k + 1) accelerates, so a linear prediction from the event point
// would overshoot). Piecewise quadratic: every method integrates it exactly, the event times are
// limited by the location tolerance only; analytic times from k + v τ + a_k τ²/2 = k + 1.
struct LevelCrossing {
  static constexpr int N = 2;
  static constexpr int max_switches = 1;
  static constexpr std::array<ode::StateKind, N> state_kinds{ode::StateKind::position,
                                                             ode::StateKind::velocity};
  struct Mode {
    int level = 0;
  };
  static double accel(int level) { return 1.0 + 0.5 * level; }
  Mode initial_mode(double, const double*) const { return {}; }
  template <class S>
  void rhs(const S&, const S* x, S* dx, const Mode& m) const {
    dx[0] = x[1];
    dx[1] = S(accel(m.level));
  }
  int num_switches(const Mode&) const { return 1; }
  template <class S>
  void switching(const S&, const S* x, const Mode& m, S* g) const {
    g[0] = x[0] - S(m.level + 1);
  }
  double next_time_event(double, const Mode&) const { return ode::never; }
  ode::EventAction on_time_event(double, double*, Mode&) const { return {}; }
  ode::EventAction on_switch(int, int, double, double*, Mode& m) const {
    ++m.level;
    return {false, true, "level", ""};
  }
};
static_assert(ode::HybridSystem<LevelCrossing>);

TEST(EventPrediction, AcceleratingLevelCrossingsAfterModeChanges) {
  LevelCrossing sys;
  std::vector<double> expected;  // analytic crossing times of x = 1 … 12 from x = 0, v = 0
  double t = 0.0, v = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double a = LevelCrossing::accel(k);
    const double tau = (-v + std::sqrt(v * v + 2.0 * a)) / a;  // x_k + vτ + aτ²/2 = x_k + 1
    t += tau;
    v += a * tau;
    expected.push_back(t);
  }
  EmbeddedStepper<LevelCrossing, RKF78> st(tight(1e-12));
  EventTimes rec;
  PropagateOptions opt;
  opt.t_end = expected.back() + 0.1;
  const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(0.0, 0.0), opt, rec);
  ASSERT_EQ(r.status, PropagationStatus::ok) << r.message;
  ASSERT_EQ(rec.events.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(rec.events[k].t, expected[k], 1e-12 * static_cast<double>(k + 1)) << "level " << k + 1;
  // cost on top of the steps: less than one re-step (12) per event on average
  const auto base = 1 + 13 * r.counters.steps + 12 * r.counters.rejected_steps;
  const double per_event = static_cast<double>(r.counters.rhs_evaluations - base) / 12.0;
  RecordProperty("level_rhs_per_event", std::to_string(per_event));
  EXPECT_LT(per_event, 12.0);
  // the curvature-aware prediction after each event makes the next step end at the next
  // crossing: at most two steps per crossing (one if the prediction lands), plus the last one
  EXPECT_LE(r.counters.steps, 2 * 12 + 1);
}

// ---- V2 (docs/model.md §9): every atmosphere / C_D section crossing located -------------------------
struct V2 {
  ode::AscentSystem sys;
  Eigen::Matrix<double, 7, 1> x0;
  double t_end;
  V2()
      : sys(mission::ascent_config_explicit(scenario::load_scenario(
            std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml"))) {
    x0 = mission::to_state<7>(sys.initial_state());
    t_end = sys.config().end.end_time_s;
  }
};

template <class St>
PropagationResult<ode::AscentSystem> run_v2(const V2& v, St& st, bool newton, EventTimes& rec) {
  PropagateOptions opt;
  opt.t_end = v.t_end;
  opt.newton_event_location = newton;
  return propagate(v.sys, st, 0.0, v.x0, opt, rec);
}

// Reference: DOPRI8(7) at rtol 1e-14 with the bracket_root() location (independent of the
// prediction and of the Newton hops). RKF7(8) at 1e-12 with the default location and with the
// bracket_root() location: the same events in the same order as the reference; both differ from
// it by the integration error only (an event time moves by the trajectory's error over the rate
// of g: at 1e-12 up to ~1e-8 s for the 192 s altitude crossing). The default location must be
// no less accurate than the bracket_root() one (a factor 2 for truncation luck: the two take
// different step sequences), and far more accurate than stepping over the kinks (0.3–3 m at
// this tolerance, bench_rk_vs_odeint): final position within 1e-3 m of the reference. And it
// costs less than 2/3 of the RHS calls.
TEST(EventPrediction, V2EventsMatchTheBracketPathReference) {
  const V2 v;
  ToleranceSettings ref_tol;
  ref_tol.rtol = 1e-14;
  ref_tol.atol_position_m = 1e-9;
  ref_tol.atol_velocity_mps = ref_tol.atol_mass_kg = 1e-12;
  DOPRI87Stepper<ode::AscentSystem> ref_st(ref_tol);
  EventTimes ref_ev;
  const auto ref = run_v2(v, ref_st, false, ref_ev);
  ASSERT_TRUE(ref.success()) << ref.message;
  ASSERT_GE(ref_ev.events.size(), 5u);

  ToleranceSettings tol;
  tol.rtol = 1e-12;
  tol.atol_position_m = tol.atol_velocity_mps = tol.atol_mass_kg = 1e-9;
  struct Run {
    PropagationResult<ode::AscentSystem> r;
    double worst_dt = 0.0, pos_err = 0.0;
  };
  auto run = [&](bool newton) {
    RKF78Stepper<ode::AscentSystem> st(tol);
    EventTimes ev;
    Run out{run_v2(v, st, newton, ev)};
    EXPECT_TRUE(out.r.success()) << out.r.message;
    EXPECT_EQ(ev.events.size(), ref_ev.events.size()) << "newton " << newton;
    for (std::size_t k = 0; k < std::min(ev.events.size(), ref_ev.events.size()); ++k) {
      EXPECT_EQ(ev.events[k].switch_index, ref_ev.events[k].switch_index) << k;
      EXPECT_EQ(ev.events[k].direction, ref_ev.events[k].direction) << k;
      out.worst_dt = std::max(out.worst_dt, std::abs(ev.events[k].t - ref_ev.events[k].t));
    }
    out.pos_err = (out.r.x.head<3>() - ref.x.head<3>()).norm();
    return out;
  };
  const Run fast = run(true), bracket = run(false);
  char buf[96];
  std::snprintf(buf, sizeof buf, "default %.3g s / %.3g m, bracket_root %.3g s / %.3g m", fast.worst_dt,
                fast.pos_err, bracket.worst_dt, bracket.pos_err);
  RecordProperty("worst_event_time_and_final_position_error", buf);
  EXPECT_LE(fast.worst_dt, 2.0 * bracket.worst_dt) << buf;
  EXPECT_LE(fast.pos_err, 2.0 * bracket.pos_err) << buf;
  EXPECT_LT(fast.pos_err, 1e-3) << buf;
  EXPECT_NEAR(fast.r.x[6], ref.x[6], 1e-9);  // mass: the rocket equation between exact events
  RecordProperty("rhs_default", std::to_string(fast.r.counters.rhs_evaluations));
  RecordProperty("rhs_bracket_root", std::to_string(bracket.r.counters.rhs_evaluations));
  EXPECT_LT(fast.r.counters.rhs_evaluations, bracket.r.counters.rhs_evaluations * 2 / 3);
}

}  // namespace
}  // namespace trajopt::integrators::rk
