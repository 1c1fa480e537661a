// The default state-event location of the driver for explicit RK steppers (crossings predicted
// so that a step ends near them, Newton on the trajectory from the step end): event times and
// states against independent references, and its cost in RHS calls (counts, not timings).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt::integrators::rk {
namespace {

// Oscillator x = cos t, v = −sin t; switches g0 = x (roots π/2 + kπ), g1 = v (roots kπ).
struct SwitchedOscillator : testsys::Oscillator {
  static constexpr int max_switches = 2;
  int num_switches(const Mode&) const { return 2; }
  template <class S>
  void switching(const S&, const S* x, const Mode&, S* g) const {
    g[0] = x[0];
    g[1] = x[1];
  }
  ode::EventAction on_switch(int i, int, double, double*, Mode&) const {
    return {false, true, i == 0 ? "x_zero" : "v_zero", ""};
  }
};
static_assert(ode::HybridSystem<SwitchedOscillator>);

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

// ---- V2 (SPEC §7): every atmosphere / C_D section crossing located -------------------------
struct V2 {
  ode::AscentSystem sys;
  Eigen::Matrix<double, 7, 1> x0;
  double t_end;
  V2()
      : sys(mission::ascent_config_explicit(scenario::load_scenario(
            std::string(TRAJOPT_SOURCE_DIR) + "/scenarios/verification/mav_two_stage_gravity_turn.yaml"))) {
    const auto a = sys.initial_state();
    for (int i = 0; i < 7; ++i) x0[i] = a[static_cast<std::size_t>(i)];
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
// prediction and of the Newton hops). RKF7(8) at 1e-12 with the default location: the same
// events in the same order; event times within 1e-8 s of the reference and the final position
// within 1e-3 m. (Why these bounds: at rtol 1e-12 the final-position error of a run with every
// kink located is ~1e-4 m, against ~0.3–3 m when the kinks are stepped across; an altitude
// error of that size moves an altitude crossing by ~1e-9 s at the vertical speeds of V2. The
// location itself is to 1e-12 s on the computed trajectory.)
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

  ToleranceSettings tol;
  tol.rtol = 1e-12;
  tol.atol_position_m = tol.atol_velocity_mps = tol.atol_mass_kg = 1e-9;
  RKF78Stepper<ode::AscentSystem> st(tol);
  EventTimes ev;
  const auto r = run_v2(v, st, true, ev);
  ASSERT_TRUE(r.success()) << r.message;
  ASSERT_EQ(ev.events.size(), ref_ev.events.size());
  ASSERT_GE(ev.events.size(), 5u);
  double worst_dt = 0.0;
  for (std::size_t k = 0; k < ev.events.size(); ++k) {
    EXPECT_EQ(ev.events[k].switch_index, ref_ev.events[k].switch_index) << k;
    EXPECT_EQ(ev.events[k].direction, ref_ev.events[k].direction) << k;
    worst_dt = std::max(worst_dt, std::abs(ev.events[k].t - ref_ev.events[k].t));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", worst_dt);
  RecordProperty("worst_event_time_difference_s", buf);
  EXPECT_LT(worst_dt, 1e-8);
  EXPECT_LT((r.x.head<3>() - ref.x.head<3>()).norm(), 1e-3);
  EXPECT_LT((r.x.segment<3>(3) - ref.x.segment<3>(3)).norm(), 1e-6);
  EXPECT_NEAR(r.x[6], ref.x[6], 1e-9);

  // ... and it is cheaper than the bracket_root() location on the same stepper and tolerance
  RKF78Stepper<ode::AscentSystem> st_b(tol);
  EventTimes ev_b;
  const auto rb = run_v2(v, st_b, false, ev_b);
  ASSERT_TRUE(rb.success()) << rb.message;
  RecordProperty("rhs_default", std::to_string(r.counters.rhs_evaluations));
  RecordProperty("rhs_bracket_root", std::to_string(rb.counters.rhs_evaluations));
  EXPECT_LT(r.counters.rhs_evaluations, rb.counters.rhs_evaluations * 2 / 3);
}

}  // namespace
}  // namespace trajopt::integrators::rk
