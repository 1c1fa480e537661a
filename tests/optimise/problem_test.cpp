#include <gtest/gtest.h>

#include "optimise/problem.hpp"

namespace opt = trajopt::optimise;

TEST(Problem, ViolationIsTheLargestSingleViolation) {
  opt::Evaluation e;
  e.eq = {-0.3, 0.1};
  e.ineq = {-5.0, 0.2};
  EXPECT_DOUBLE_EQ(opt::constraint_violation(e), 0.3);  // |h| counts both signs, g only above 0
  e.ineq = {0.7};
  EXPECT_DOUBLE_EQ(opt::constraint_violation(e), 0.7);
  e.eq = {std::nan("")};
  EXPECT_EQ(opt::constraint_violation(e), HUGE_VAL);
}

TEST(Problem, FeasibilityUsesTheTolerance) {
  opt::Evaluation e;
  e.objective = 3.0;
  e.eq = {1e-7};
  EXPECT_TRUE(opt::assess(e, 1e-6).feasible);
  EXPECT_FALSE(opt::assess(e, 1e-8).feasible);
  e.ok = false;  // a failed evaluation is never feasible, whatever its penalty values say
  EXPECT_FALSE(opt::assess(e, 1e-6).feasible);
  EXPECT_TRUE(opt::assess(e, 1e-6).failed);
}

TEST(Problem, FeasibilityFirstComparison) {
  const opt::Assessment feas_lo{1.0, 0.0, true, false}, feas_hi{2.0, 1e-9, true, false};
  const opt::Assessment inf_small{-100.0, 0.1, false, false}, inf_large{-200.0, 0.5, false, false};
  const opt::Assessment failed{-1e9, 0.0, false, true};
  EXPECT_TRUE(opt::better(feas_lo, feas_hi));
  EXPECT_FALSE(opt::better(feas_hi, feas_lo));
  EXPECT_TRUE(opt::better(feas_hi, inf_small));   // feasible beats infeasible, even with higher f
  EXPECT_TRUE(opt::better(inf_small, inf_large)); // both infeasible: lower violation wins
  EXPECT_TRUE(opt::better(inf_large, failed));    // failures rank last
  EXPECT_FALSE(opt::better(feas_lo, feas_lo));    // strict
  EXPECT_TRUE(opt::better(opt::Assessment{1.0, 0.2, false, false}, opt::Assessment{2.0, 0.2, false, false}));
}

TEST(Problem, SignificantImprovementIgnoresRoundoffGains) {
  const opt::Assessment a{1.0, 0.0, true, false};
  const opt::Assessment a_eps{1.0 - 1e-13, 0.0, true, false};
  const opt::Assessment a_real{0.99, 0.0, true, false};
  EXPECT_TRUE(opt::better(a_eps, a));
  EXPECT_FALSE(opt::significantly_better(a_eps, a, 1e-9));
  EXPECT_TRUE(opt::significantly_better(a_real, a, 1e-9));
  EXPECT_TRUE(opt::significantly_better(a, opt::Assessment{-5.0, 1.0, false, false}, 1e-9));
}

TEST(Problem, FailureEvaluationCarriesFinitePenalties) {
  const auto e = opt::Evaluation::failure("propagation failed: step size underflow", 1e6, 2, 1);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.eq.size(), 2u);
  EXPECT_EQ(e.ineq.size(), 1u);
  EXPECT_TRUE(std::isfinite(e.objective));
  EXPECT_EQ(e.reason, "propagation failed: step size underflow");
}
