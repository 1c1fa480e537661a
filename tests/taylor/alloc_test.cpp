// No heap allocation per TSI step: global operator new is replaced in this test binary and
// counted while a thread-local flag is raised. Recording (first step in a mode) may allocate;
// every later step, dense() and state_at() must not.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "integrators/taylor/taylor_stepper.hpp"
#include "support/counting_allocator.hpp"
#include "taylor/test_systems.hpp"


namespace trajopt::taylor {
namespace {

using testing::Kepler;
using testing::KeplerOrbit;

TEST(TaylorStepperAllocation, NoAllocationPerStepDenseOrStateAt) {
  integrators::ToleranceSettings tol;
  tol.rtol = 1e-14;
  for (const StepSizeRule rule : {StepSizeRule::jorba_zou, StepSizeRule::scott_martini}) {
    const Kepler sys;
    TaylorStepper<Kepler> st(tol, {}, {.order = 25, .rule = rule});
    TaylorStepper<Kepler>::State x = TaylorStepper<Kepler>::State::Zero(), xn = x, xd = x;
    const auto s0 = KeplerOrbit{}.state(0);
    for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
    double t = 0, h = 0;
    ASSERT_EQ(st.step(sys, {}, t, x, 1e9, h, xn), integrators::StepStatus::ok);  // records the tape
    t += h;
    x = xn;
    trajopt::testing_support::counting_allocations = true;
    trajopt::testing_support::allocation_count = 0;
    for (int i = 0; i < 200; ++i) {
      ASSERT_EQ(st.step(sys, {}, t, x, 1e9, h, xn), integrators::StepStatus::ok);
      st.dense(t + 0.5 * h, xd);
      ASSERT_EQ(st.state_at(sys, {}, t + 0.25 * h, xd), integrators::StepStatus::ok);
      t += h;
      x = xn;
    }
    trajopt::testing_support::counting_allocations = false;
    EXPECT_EQ(trajopt::testing_support::allocation_count, 0);
  }
}

}  // namespace
}  // namespace trajopt::taylor
