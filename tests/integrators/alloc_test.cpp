// No heap allocation per integration step. This file replaces the global operator
// new/delete of the whole test_integrators executable with counting versions (forwarding to
// malloc/free); counting is enabled only inside the measured regions.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <new>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"
#include "ode/ascent.hpp"
#include "ode/verification_cases.hpp"
#include "support/counting_allocator.hpp"


namespace trajopt::integrators::rk {
namespace {

using testsys::Kepler;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct CountScope {
  CountScope() {
    trajopt::testing_support::allocation_count = 0;
    trajopt::testing_support::counting_allocations = true;
  }
  ~CountScope() { trajopt::testing_support::counting_allocations = false; }
};

TEST(NoAllocation, CounterWorks) {
  long n = 0;
  {
    CountScope c;
    auto* p = new double[4];
    delete[] p;
    n = trajopt::testing_support::allocation_count;
  }
  EXPECT_EQ(n, 1);
}

template <class St>
void check_steps(St& st) {
  Kepler sys;
  const Vec6 x0 = (Vec6() << 3.896e6, 0, 0, 0, 3500.0, 0).finished();
  Vec6 x = x0, xn, xd;
  double t = 0.0, h = 0.0;
  st.reset(t, x, 10.0);
  for (int i = 0; i < 5; ++i) {  // warm-up
    ASSERT_EQ(st.step(sys, {}, t, x, 1e9, h, xn), StepStatus::ok);
    t += h;
    x = xn;
  }
  long n = 0;
  {
    CountScope c;
    for (int i = 0; i < 1000; ++i) {
      if (st.step(sys, {}, t, x, 1e9, h, xn) != StepStatus::ok) break;
      st.dense(t + 0.5 * h, xd);
      st.state_at(sys, {}, t + 0.25 * h, xd);
      t += h;
      x = xn;
    }
    n = trajopt::testing_support::allocation_count;
  }
  EXPECT_EQ(n, 0);
  EXPECT_GT(t, 1000.0);
}

TEST(NoAllocation, StepDenseStateAt) {
  ToleranceSettings tol;
  tol.rtol = 1e-12;
  EmbeddedStepper<Kepler, RKF45> a(tol);
  check_steps(a);
  EmbeddedStepper<Kepler, RKF78> b(tol);
  check_steps(b);
  EmbeddedStepper<Kepler, DOPRI87> c(tol);
  check_steps(c);
  FixedStepper<Kepler> d(5.0);
  check_steps(d);
}

void whole_propagation_with_events(bool newton) {
  // a whole propagate() — steps, event location, on_switch (short SSO names), resets, result
  testsys::BouncingBall sys;
  EmbeddedStepper<testsys::BouncingBall, RKF78> st;
  PropagateOptions opt;
  opt.t_end = 20.0;
  opt.newton_event_location = newton;
  NullObserver obs;
  propagate(sys, st, 0.0, Eigen::Vector2d(10.0, 0.0), opt, obs);  // warm-up
  long n = 0;
  std::int64_t events = 0;
  {
    CountScope c;
    const auto r = propagate(sys, st, 0.0, Eigen::Vector2d(10.0, 0.0), opt, obs);
    events = r.events;
    n = trajopt::testing_support::allocation_count;
  }
  EXPECT_GT(events, 5);
  EXPECT_EQ(n, 0);
}

TEST(NoAllocation, WholePropagationWithEvents) { whole_propagation_with_events(false); }
TEST(NoAllocation, WholePropagationWithNewtonEventLocation) { whole_propagation_with_events(true); }


// The ascent's events carry typed facts: handling one formats no text and allocates nothing;
// the text is made only when an observer writes it (ode::event_text), and is what events.csv
// has always said.
TEST(NoAllocation, AscentEventsFormatTextOnlyWhenAsked) {
  const ode::AscentSystem sys(ode::verification::mav_two_stage_gravity_turn());
  std::array<double, 7> x = sys.initial_state();
  x[6] = 111.0;
  auto m = sys.initial_mode(69.0, x.data());
  ode::EventAction act;
  {
    CountScope c;
    act = sys.on_time_event(70.0, x.data(), m);  // staging + burnout + phase
    EXPECT_EQ(trajopt::testing_support::allocation_count, 0);
  }
  EXPECT_TRUE(act.name.empty());
  const auto text = ode::event_text(sys, act);
  EXPECT_EQ(text.name, "staging+burnout+phase");
  EXPECT_EQ(text.detail, "stage 1 inert 25 kg; stage 1; pitch_program -> coast");
  EXPECT_EQ(ode::event_text(sys, act, false).detail, "");
  // A Mach knot crossed upwards.
  std::array<ode::AscentSwitch, ode::AscentSystem::max_switches> kinds{};
  const int n = sys.switch_layout(m, kinds.data());
  int up = -1;
  for (int i = 0; i < n; ++i)
    if (kinds[static_cast<std::size_t>(i)] == ode::AscentSwitch::mach_upper) up = i;
  ASSERT_GE(up, 0);
  const double knot = sys.drag_coefficient().upper_mach(m.cd_segment);
  {
    CountScope c;
    act = sys.on_switch(up, +1, 75.0, x.data(), m);
    EXPECT_EQ(trajopt::testing_support::allocation_count, 0);
  }
  char expected[64];
  std::snprintf(expected, sizeof expected, "M=%.10g rising", knot);
  EXPECT_EQ(ode::event_text(sys, act).name, "mach_section");
  EXPECT_EQ(ode::event_text(sys, act).detail, expected);
}

}  // namespace
}  // namespace trajopt::integrators::rk
