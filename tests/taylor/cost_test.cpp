// Per-step cost of TSI in RHS-evaluation equivalents. A measurement, not
// a test: disabled by default; run with --gtest_also_run_disabled_tests --gtest_filter='*Cost*'.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "integrators/taylor/taylor_stepper.hpp"
#include "taylor/test_systems.hpp"

namespace trajopt::taylor {
namespace {

using Clock = std::chrono::steady_clock;

TEST(TaylorCost, DISABLED_KeplerStepInRhsEquivalents) {
  const testing::Kepler sys;
  using State = TaylorStepper<testing::Kepler>::State;
  State x = State::Zero(), xn = x, dx = x;
  const auto s0 = testing::KeplerOrbit{}.state(0);
  for (int i = 0; i < 6; ++i) x[i] = static_cast<double>(s0[static_cast<std::size_t>(i)]);
  // double RHS
  const int n_rhs = 2'000'000;
  State xr = x;
  const auto t0 = Clock::now();
  for (int i = 0; i < n_rhs; ++i) {
    sys.rhs(0.0, xr.data(), dx.data(), {});
    xr[0] += 1e-300 * dx[3];  // keep the calls live
  }
  const double t_rhs = std::chrono::duration<double>(Clock::now() - t0).count() / n_rhs;
  for (const int order : {10, 15, 20, 25, 30}) {
    integrators::ToleranceSettings tol;
    tol.rtol = 1e-15;
    TaylorStepper<testing::Kepler> st(tol, {}, {.order = order});
    State y = x;
    double t = 0, h = 0;
    (void)st.step(sys, {}, t, y, 1e9, h, xn);  // record
    const int n = 100'000;
    const auto t1 = Clock::now();
    for (int i = 0; i < n; ++i) {
      (void)st.step(sys, {}, t, y, 1e9, h, xn);
      t += h;
      y = xn;
    }
    const double t_step = std::chrono::duration<double>(Clock::now() - t1).count() / n;
    std::printf("order %2d: %zu tape ops, step %.3g us, double RHS %.3g ns, ratio %.1f RHS evaluations\n", order,
                st.last_expansion()->num_live_operations(), t_step * 1e6, t_rhs * 1e9, t_step / t_rhs);
  }
}

}  // namespace
}  // namespace trajopt::taylor
