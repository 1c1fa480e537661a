// No heap allocation per integration step. This file replaces the global operator
// new/delete of the whole test_integrators executable with counting versions (forwarding to
// malloc/free); counting is enabled only inside the measured regions.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"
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

}  // namespace
}  // namespace trajopt::integrators::rk
