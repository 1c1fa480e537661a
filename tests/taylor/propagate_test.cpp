// The TSI stepper plugged into the event-aware driver (integrators/propagate.hpp) on the real
// model code: the `kepler` verification system (models/gravity.hpp traced into the tape).
#include <gtest/gtest.h>

#include <cmath>

#include "integrators/propagate.hpp"
#include "integrators/taylor/taylor_stepper.hpp"
#include "ode/verification_cases.hpp"

namespace trajopt::taylor {
namespace {

TEST(TaylorPropagate, KeplerVerificationSystemThroughTheDriverMatchesTheAnalyticOrbit) {
  const ode::TwoBodySystem sys(ode::verification::kepler(10.0));  // ends by its time event
  integrators::ToleranceSettings tol;
  tol.rtol = 1e-14;
  tol.atol_position_m = 1e-9;
  tol.atol_velocity_mps = 1e-12;
  TaylorStepper<ode::TwoBodySystem> st(tol, {}, {.order = 20});
  const auto s0 = sys.initial_state();
  const Eigen::Matrix<double, 6, 1> x0(s0.data());
  integrators::PropagateOptions opt;
  const auto res = integrators::propagate(sys, st, 0.0, x0, opt);
  ASSERT_TRUE(res.success()) << res.message;
  EXPECT_NEAR(res.t, 10 * sys.period_s(), 1e-9);
  const auto ref = sys.analytic_state(res.t);
  const double err = std::hypot(res.x[0] - ref.r.x, res.x[1] - ref.r.y, res.x[2] - ref.r.z);
  EXPECT_LT(err, 1e-3);  // m, over 10 periods of a 3909.5 km orbit (1e-10 relative)
  EXPECT_EQ(st.taylor_system().num_recordings(), 1u);
  EXPECT_GT(res.counters.steps, 50);
  EXPECT_EQ(res.counters.steps, res.counters.rhs_evaluations);  // one Taylor expansion per step
}

}  // namespace
}  // namespace trajopt::taylor
