// Convergence order of every tableau measured with fixed steps: the global error at a fixed
// end time scales as h^p, so log2(err(h)/err(h/2)) → p. Both weight sets of the embedded pairs
// are measured (b: 5/8/8, bhat: 4/7/7). Reference: the analytic Kepler solution (e = 0.5,
// normalised units μ = a = 1, one period) and the analytic solution of the forced decay.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "integrators/propagate.hpp"
#include "integrators/rk/steppers.hpp"
#include "integrators/test_systems.hpp"

namespace trajopt::integrators::rk {
namespace {

using testsys::Kepler;
using testsys::KeplerOrbit;

template <class T>
double kepler_error(int n_steps, Propagated which) {
  Kepler sys;
  sys.mu = 1.0;
  const KeplerOrbit orb{1.0, 1.0, 0.2};
  const double T_end = 0.7 * orb.period();  // not a full period: no symmetric cancellation
  FixedStepper<Kepler, T> st(T_end / n_steps, which);
  const auto s0 = orb.state(0.0);
  Eigen::Matrix<double, 6, 1> x0;
  for (int i = 0; i < 6; ++i) x0[i] = s0[static_cast<std::size_t>(i)];
  PropagateOptions opt;
  opt.t_end = T_end;
  const auto res = propagate(sys, st, 0.0, x0, opt);
  EXPECT_EQ(res.status, PropagationStatus::ok);
  const auto se = orb.state(T_end);
  double e2 = 0.0;
  for (int i = 0; i < 6; ++i)
    e2 += (res.x[i] - se[static_cast<std::size_t>(i)]) * (res.x[i] - se[static_cast<std::size_t>(i)]);
  return std::sqrt(e2);
}

// Local error of one step of size h from periapsis; scales as h^(p+1).
template <class T>
double local_error(double h, Propagated which) {
  Kepler sys;
  sys.mu = 1.0;
  const KeplerOrbit orb{1.0, 1.0, 0.2};
  FixedStepper<Kepler, T> st(h, which);
  const auto s0 = orb.state(0.0), s1 = orb.state(h);
  Eigen::Matrix<double, 6, 1> x0, x1 = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < 6; ++i) x0[i] = s0[static_cast<std::size_t>(i)];
  st.reset(0.0, x0, h);
  double ht = 0.0;
  EXPECT_EQ(st.step(sys, {}, 0.0, x0, h, ht, x1), StepStatus::ok);
  EXPECT_EQ(ht, h);
  double e2 = 0.0;
  for (int i = 0; i < 6; ++i)
    e2 += (x1[i] - s1[static_cast<std::size_t>(i)]) * (x1[i] - s1[static_cast<std::size_t>(i)]);
  return std::sqrt(e2);
}

template <class T>
void expect_local_order(Propagated which, int p, double h0, double h1) {
  double last = 0.0;
  for (double h = h0; h > h1; h *= 0.5) {
    const double e1 = local_error<T>(h, which), e2 = local_error<T>(0.5 * h, which);
    const double slope = std::log2(e1 / e2);
    std::printf("  local %-8s %s h=%.4f err=%.3e  h/2 err=%.3e  slope %.2f (p+1 = %d)\n",
                std::string(T::name).c_str(), which == Propagated::high ? "high" : "low ", h, e1,
                e2, slope, p + 1);
    last = slope;
  }
  EXPECT_NEAR(last, p + 1, 0.3) << T::name;
}

template <class T>
void expect_order(Propagated which, int p, int n0, int n1) {
  // slopes over successive halvings in [n0, n1]; the last (most asymptotic) must match p
  double slope = 0.0;
  for (int n = n0; n < n1; n *= 2) {
    const double e1 = kepler_error<T>(n, which), e2 = kepler_error<T>(2 * n, which);
    slope = std::log2(e1 / e2);
    std::printf("  %-8s %s n=%4d err=%.3e  n=%4d err=%.3e  slope %.2f\n",
                std::string(T::name).c_str(), which == Propagated::high ? "high" : "low ", n, e1,
                2 * n, e2, slope);
    EXPECT_GT(e2, 1e-13) << "error too small to measure the order reliably";
  }
  EXPECT_NEAR(slope, p, 0.3) << T::name;
}

// Global error, in the range where it is far above round-off (≥ 1e-13) and asymptotic.
TEST(Convergence, GlobalRK4ErrorRatio16) {
  expect_order<RK4>(Propagated::high, 4, 320, 1280);
  const double r = kepler_error<RK4>(640, Propagated::high) / kepler_error<RK4>(1280, Propagated::high);
  EXPECT_NEAR(r, 16.0, 1.0);
}
TEST(Convergence, GlobalRKF45) {
  expect_order<RKF45>(Propagated::high, 5, 80, 320);
  expect_order<RKF45>(Propagated::low, 4, 160, 640);
}
TEST(Convergence, GlobalRKF78High) { expect_order<RKF78>(Propagated::high, 8, 10, 40); }

// Local error (one step from periapsis): ≈ h^(p+1); clean for the 8th-order pairs, whose
// global errors reach the round-off floor (~4e-14 here) before the slope settles.
TEST(Convergence, LocalErrorOrders) {
  expect_local_order<RK4>(Propagated::high, 4, 0.1, 0.03);
  expect_local_order<RKF45>(Propagated::high, 5, 0.1, 0.03);
  expect_local_order<RKF45>(Propagated::low, 4, 0.05, 0.02);
  expect_local_order<RKF78>(Propagated::high, 8, 0.4, 0.15);
  expect_local_order<RKF78>(Propagated::low, 7, 0.4, 0.15);
  expect_local_order<DOPRI87>(Propagated::high, 8, 0.4, 0.15);
  expect_local_order<DOPRI87>(Propagated::low, 7, 0.2, 0.07);
}

// Non-autonomous right-hand side: a wrong stage time c_i would drop the order.
template <class T>
double decay_local_error(double h) {
  testsys::ForcedDecay sys;
  const double t0 = 0.3, x0v = sys.exact(t0, 2.0);
  FixedStepper<testsys::ForcedDecay, T> st(h);
  Eigen::Matrix<double, 1, 1> x0, x1 = Eigen::Matrix<double, 1, 1>::Zero();
  x0[0] = x0v;
  st.reset(t0, x0, h);
  double ht = 0.0;
  EXPECT_EQ(st.step(sys, {}, t0, x0, h, ht, x1), StepStatus::ok);
  return std::abs(x1[0] - sys.exact(t0 + h, 2.0));
}
TEST(Convergence, NonAutonomousStageTimes) {
  auto slope = [](auto f, double h) { return std::log2(f(h) / f(0.5 * h)); };
  EXPECT_NEAR(slope(decay_local_error<RK4>, 0.1), 5.0, 0.3);
  EXPECT_NEAR(slope(decay_local_error<RKF45>, 0.1), 6.0, 0.3);
  EXPECT_NEAR(slope(decay_local_error<RKF78>, 0.4), 9.0, 0.3);
  EXPECT_NEAR(slope(decay_local_error<DOPRI87>, 1.6), 9.0, 0.3);  // at h = 0.2 the error is round-off
  std::printf("  decay slopes %.2f %.2f %.2f %.2f\n", slope(decay_local_error<RK4>, 0.1),
              slope(decay_local_error<RKF45>, 0.1), slope(decay_local_error<RKF78>, 0.4),
              slope(decay_local_error<DOPRI87>, 1.6));
}

}  // namespace
}  // namespace trajopt::integrators::rk
