#include <gtest/gtest.h>

#include <cmath>

#include "ode/rk4_driver.hpp"
#include "ode/verification_cases.hpp"

namespace trajopt::ode {
namespace {

TEST(FallingBody, Seed000Table81) {
  const FallingBodySystem sys(verification::falling_body());
  // Petrovic-T Table 8.1: v = −9.81, −49.05, −147.15, −245.25 m/s at 1, 5, 15, 25 s.
  const double times[] = {1, 5, 15, 25}, v[] = {-9.81, -49.05, -147.15, -245.25};
  for (int i = 0; i < 4; ++i) {
    const auto res = testing::propagate_rk4(sys, sys.initial_state(), 0.1, times[i]);
    EXPECT_NEAR(res.x[5], v[i], 1e-11);
    EXPECT_NEAR(res.x[2], -0.5 * 9.81 * times[i] * times[i], 1e-9);
  }
  const auto end = testing::propagate_rk4(sys, sys.initial_state(), 0.1, 1e9);
  EXPECT_TRUE(end.terminated);
  EXPECT_DOUBLE_EQ(end.t, 25.0);
}

TEST(TwoBody, OnePeriodAgainstAnalyticKeplerAndEnergy) {
  const TwoBodySystem sys(verification::kepler(1.0));
  const auto x0 = sys.initial_state();
  const auto res = testing::propagate_rk4(sys, x0, 2.0, 1e9);
  ASSERT_TRUE(res.terminated);
  const double T = sys.period_s();
  EXPECT_NEAR(res.t, T, 1e-9);
  const auto an = sys.analytic_state(res.t);
  // After one period the analytic state is the initial one.
  EXPECT_NEAR(an.r.x, x0[0], 1e-5);
  EXPECT_NEAR(an.r.y, x0[1], 1e-5);
  const double err = std::sqrt(std::pow(res.x[0] - an.r.x, 2) + std::pow(res.x[1] - an.r.y, 2) + std::pow(res.x[2] - an.r.z, 2));
  EXPECT_LT(err, 1e-2);  // RK4, h = 2 s over a 7000 s orbit: local error ~ (h/T)^5 r per step
  auto energy = [&](const std::array<double, 6>& x) {
    return 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - constants::mars::mu / std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  };
  EXPECT_NEAR(energy(res.x) / energy(x0), 1.0, 1e-10);
  // Mid-orbit comparison too.
  const auto half = testing::propagate_rk4(sys, x0, 2.0, 0.5 * T);
  const auto an2 = sys.analytic_state(half.t);
  EXPECT_NEAR(half.x[2], an2.r.z, 1e-2);
}

}  // namespace
}  // namespace trajopt::ode
