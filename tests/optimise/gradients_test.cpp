#include <gtest/gtest.h>

#include <cmath>

#include "optimise/gradients.hpp"
#include "test_problems.hpp"

namespace opt = trajopt::optimise;

namespace {

// Smooth objective and constraints with hand-derived derivatives, derivatives O(1) at the test
// points. Records every evaluated point so tests can check that no step leaves the bounds.
class Smooth final : public opt::Problem {
 public:
  std::size_t dimension() const override { return 3; }
  std::size_t n_eq() const override { return 1; }
  std::size_t n_ineq() const override { return 1; }
  std::vector<double> lower() const override { return {-2.0, -2.0, 0.5}; }
  std::vector<double> upper() const override { return {2.0, 2.0, 3.0}; }
  std::vector<double> scale() const override { return {1.0, 1.0, 1.0}; }
  opt::Evaluation evaluate(const double* x) const override {
    for (int i = 0; i < 3; ++i)
      if (x[i] < lower()[i] || x[i] > upper()[i]) out_of_bounds = true;
    opt::Evaluation e;
    e.objective = std::exp(x[0]) * std::sin(x[1]) + x[2] * x[2] * x[2] / (1.0 + x[0] * x[0]);
    e.eq = {x[0] * x[1] * x[2] - 1.0};
    e.ineq = {std::log(1.0 + x[0] * x[0] + x[1] * x[1]) - x[2]};
    return e;
  }
  bool has_gradient() const override { return true; }
  bool gradient(const double* x, opt::Gradient& g) const override {
    const double d = 1.0 + x[0] * x[0], q = 1.0 + x[0] * x[0] + x[1] * x[1];
    g.objective = {std::exp(x[0]) * std::sin(x[1]) - 2.0 * x[0] * x[2] * x[2] * x[2] / (d * d),
                   std::exp(x[0]) * std::cos(x[1]), 3.0 * x[2] * x[2] / d};
    g.jacobian = {x[1] * x[2], x[0] * x[2], x[0] * x[1],  //
                  2.0 * x[0] / q, 2.0 * x[1] / q, -1.0};
    return true;
  }
  mutable bool out_of_bounds = false;
};

}  // namespace

TEST(Gradients, StepSizesFollowTheScale) {
  const double eps = std::numeric_limits<double>::epsilon();
  EXPECT_DOUBLE_EQ(opt::fd_step(0.0, 2.0, opt::FdScheme::forward), std::sqrt(eps) * 2.0);
  EXPECT_DOUBLE_EQ(opt::fd_step(-300.0, 2.0, opt::FdScheme::forward), std::sqrt(eps) * 300.0);
  EXPECT_DOUBLE_EQ(opt::fd_step(5.0, 1.0, opt::FdScheme::central), std::cbrt(eps) * 5.0);
}

// Forward differences err by ~h·f''/2 with h ~ 1.5e-8 → relative error ~1e-8 for O(1)
// derivatives; central by ~h²·f'''/6 + eps·f/h with h ~ 6e-6 → ~1e-10.
TEST(Gradients, ForwardAndCentralAgreeWithAnalyticInTheInterior) {
  Smooth p;
  const double x[3] = {0.3, -0.7, 1.4};
  const auto fwd = opt::check_gradient(p, x, opt::FdScheme::forward);
  const auto cen = opt::check_gradient(p, x, opt::FdScheme::central);
  ASSERT_TRUE(fwd.available);
  RecordProperty("forward", fwd.message);
  RecordProperty("central", cen.message);
  EXPECT_LT(fwd.max_rel_error, 1e-7) << fwd.message;
  EXPECT_LT(cen.max_rel_error, 1e-9) << cen.message;
  EXPECT_EQ(fwd.evaluations, 1u + 3u);
  EXPECT_EQ(cen.evaluations, 1u + 6u);
  EXPECT_FALSE(p.out_of_bounds);
}

TEST(Gradients, StepsInwardAtBoundsAndKeepAccuracy) {
  Smooth p;
  const double at_upper[3] = {2.0, -2.0, 3.0};  // x0, x2 at their upper bounds, x1 at its lower
  const auto fwd = opt::check_gradient(p, at_upper, opt::FdScheme::forward);
  const auto cen = opt::check_gradient(p, at_upper, opt::FdScheme::central);
  RecordProperty("forward", fwd.message);
  RecordProperty("central", cen.message);
  EXPECT_LT(fwd.max_rel_error, 1e-6) << fwd.message;
  // the one-sided second-order formula keeps O(h²): far better than first order
  EXPECT_LT(cen.max_rel_error, 1e-9) << cen.message;
  EXPECT_FALSE(p.out_of_bounds);
}

TEST(Gradients, CheckModeFindsAWrongDerivative) {
  class Wrong final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 2; }
    std::vector<double> lower() const override { return {-1, -1}; }
    std::vector<double> upper() const override { return {1, 1}; }
    opt::Evaluation evaluate(const double* x) const override {
      opt::Evaluation e;
      e.objective = x[0] * x[0] + 3.0 * x[1];
      return e;
    }
    bool has_gradient() const override { return true; }
    bool gradient(const double* x, opt::Gradient& g) const override {
      g.objective = {2.0 * x[0], 2.0};  // should be 3
      g.jacobian.clear();
      return true;
    }
  } p;
  const double x[2] = {0.5, 0.5};
  const auto c = opt::check_gradient(p, x);
  EXPECT_NEAR(c.max_rel_error, 1.0 / 3.0, 1e-6);
  EXPECT_EQ(c.worst_row, 0u);
  EXPECT_EQ(c.worst_variable, 1u);
}

TEST(Gradients, ComputeGradientPrefersAnalyticAndFallsBackToFd) {
  Smooth p;
  const double x[3] = {0.1, 0.2, 1.0};
  const opt::Evaluation f0 = p.evaluate(x);
  opt::Gradient g;
  auto st = opt::compute_gradient(p, x, f0, opt::GradientMode::automatic, g);
  EXPECT_TRUE(st.analytic);
  EXPECT_EQ(st.evaluations, 0u);
  st = opt::compute_gradient(p, x, f0, opt::GradientMode::central, g);
  EXPECT_FALSE(st.analytic);
  EXPECT_EQ(st.evaluations, 6u);
  EXPECT_EQ(g.jacobian.size(), 6u);
  trajopt::optimise::testing::CircleLine no_derivatives(false);
  const double y[2] = {1.0, 2.0};
  st = opt::compute_gradient(no_derivatives, y, no_derivatives.evaluate(y), opt::GradientMode::automatic, g);
  EXPECT_FALSE(st.analytic);
  EXPECT_NEAR(g.objective[1], 4.0, 1e-6);
  EXPECT_NEAR(g.jacobian[0], 1.0, 1e-7);
}

TEST(Gradients, FailedPerturbedEvaluationIsRetriedOnTheOtherSide) {
  // evaluation fails for x > 0.5: at x = 0.5 the forward step fails, the backward one works
  class Cliff final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 1; }
    std::vector<double> lower() const override { return {-1}; }
    std::vector<double> upper() const override { return {1}; }
    opt::Evaluation evaluate(const double* x) const override {
      if (x[0] > 0.5) return opt::Evaluation::failure("beyond the cliff", 1e6, 0, 0);
      opt::Evaluation e;
      e.objective = x[0] * x[0];
      return e;
    }
  } p;
  const double x[1] = {0.5};
  opt::Gradient g;
  const auto st = opt::finite_difference_gradient(p, x, p.evaluate(x), opt::FdScheme::forward, g);
  EXPECT_TRUE(st.ok);
  EXPECT_EQ(st.reason, "beyond the cliff");
  EXPECT_NEAR(g.objective[0], 1.0, 1e-7);
}
