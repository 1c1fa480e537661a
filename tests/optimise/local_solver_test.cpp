#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "optimise/ipopt_solver.hpp"
#include "optimise/nlopt_slsqp.hpp"
#include "test_problems.hpp"

namespace opt = trajopt::optimise;
using opt::testing::CircleLine;
using opt::testing::Hs71;

namespace {

opt::LocalOptions tight() {
  opt::LocalOptions o;
  o.constraint_tolerance = 1e-8;
  o.xtol_rel = 1e-10;
  o.ftol_rel = 1e-14;
  o.optimality_tolerance = 1e-10;
  return o;
}

// HS71 optimum (Hock & Schittkowski 1981, problem 71).
constexpr double kHs71F = 17.0140173;
const double kHs71X[4] = {1.0, 4.74299963, 3.82114998, 1.37940829};

}  // namespace

class BothSolvers : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<opt::LocalSolver> make(opt::LocalOptions o = tight()) const {
    if (GetParam() == "slsqp") return std::make_unique<opt::NloptSlsqp>(o);
    return std::make_unique<opt::IpoptSolver>(o);
  }
};

TEST_P(BothSolvers, CircleLineAnalyticOptimum) {
  for (bool analytic : {true, false}) {
    CircleLine p(analytic);
    const auto r = make()->solve(p, {3.0, -7.0});
    EXPECT_EQ(r.status, opt::LocalStatus::success) << r.message;
    EXPECT_TRUE(r.feasible);
    EXPECT_NEAR(r.x[0], 0.5, 1e-6);
    EXPECT_NEAR(r.x[1], 0.5, 1e-6);
    EXPECT_NEAR(r.objective, 0.5, 1e-8);
    EXPECT_LE(r.violation, 1e-8);
    EXPECT_GT(r.evaluations, 1u);
  }
}

TEST_P(BothSolvers, Hs71PublishedOptimum) {
  for (bool analytic : {true, false}) {
    Hs71 p(analytic);
    const auto r = make()->solve(p, {1.0, 5.0, 5.0, 1.0});
    EXPECT_EQ(r.status, opt::LocalStatus::success) << r.message;
    EXPECT_TRUE(r.feasible);
    EXPECT_NEAR(r.objective, kHs71F, 1e-6);  // published to 9 significant digits
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], kHs71X[i], 1e-5) << "x" << i << (analytic ? " analytic" : " fd");
  }
}

TEST_P(BothSolvers, StopFlagHonouredInsideTheSolve) {
  // The problem raises the flag on its 5th evaluation; the solve must end right there.
  class Raising final : public opt::Problem {
   public:
    explicit Raising(std::atomic<bool>* f) : flag_(f) {}
    std::size_t dimension() const override { return 4; }
    std::vector<double> lower() const override { return std::vector<double>(4, -5.0); }
    std::vector<double> upper() const override { return std::vector<double>(4, 5.0); }
    opt::Evaluation evaluate(const double* x) const override {
      if (++count_ >= 5) flag_->store(true);
      opt::Evaluation e;
      e.objective = 0;
      for (int i = 0; i < 4; ++i) e.objective += (x[i] - 1) * (x[i] - 1) * (1 + i);
      return e;
    }
    std::atomic<bool>* flag_;
    mutable int count_ = 0;
  };
  std::atomic<bool> flag{false};
  Raising p(&flag);
  opt::SolveControl ctl;
  ctl.stop = &flag;
  const auto r = make()->solve(p, {4.0, 4.0, -4.0, -4.0}, ctl);
  EXPECT_EQ(r.status, opt::LocalStatus::interrupted) << r.message;
  EXPECT_LE(r.evaluations, 5u + 4u + 1u);  // at most one finite-difference sweep + the re-check
}

TEST_P(BothSolvers, EvaluationBudgetHonoured) {
  Hs71 p(false);
  opt::SolveControl ctl;
  ctl.max_evaluations = 12;
  const auto r = make()->solve(p, {1.0, 5.0, 5.0, 1.0}, ctl);
  EXPECT_EQ(r.status, opt::LocalStatus::evaluation_limit) << r.message;
  EXPECT_LE(r.evaluations, 12u + 4u + 1u);
}

// The gradient cap counts analytic gradients too (they cost no evaluation): HS71 needs more than
// three iterations from this start, so the solve stops on the cap, with at most 3 gradients.
TEST_P(BothSolvers, GradientCapCountsAnalyticGradients) {
  class Counting final : public opt::Problem {
   public:
    std::size_t dimension() const override { return h_.dimension(); }
    std::size_t n_eq() const override { return h_.n_eq(); }
    std::size_t n_ineq() const override { return h_.n_ineq(); }
    std::vector<double> lower() const override { return h_.lower(); }
    std::vector<double> upper() const override { return h_.upper(); }
    opt::Evaluation evaluate(const double* x) const override { return h_.evaluate(x); }
    bool has_gradient() const override { return true; }
    bool gradient(const double* x, opt::Gradient& g) const override {
      ++gradients;
      return h_.gradient(x, g);
    }
    Hs71 h_{true};
    mutable int gradients = 0;
  } p;
  opt::LocalOptions o = tight();
  o.max_gradients = 3;
  const auto r = make(o)->solve(p, {1.0, 5.0, 5.0, 1.0});
  EXPECT_EQ(r.status, opt::LocalStatus::iteration_limit) << r.message;
  EXPECT_LE(p.gradients, 3);
  EXPECT_GT(std::abs(r.objective - kHs71F), 1e-6);  // stopped short of the optimum
  Counting uncapped;
  const auto full = make()->solve(uncapped, {1.0, 5.0, 5.0, 1.0});
  EXPECT_EQ(full.status, opt::LocalStatus::success) << full.message;
  EXPECT_GT(uncapped.gradients, 3);
}

TEST_P(BothSolvers, FailingEvaluationIsSurvived) {
  // every evaluation fails: no exception, a result with status evaluation_failed
  class AlwaysFails final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 2; }
    std::size_t n_ineq() const override { return 1; }
    std::vector<double> lower() const override { return {0, 0}; }
    std::vector<double> upper() const override { return {1, 1}; }
    opt::Evaluation evaluate(const double*) const override {
      return opt::Evaluation::failure("integrator: step size underflow", 1e3, 0, 1);
    }
  } p;
  const auto r = make()->solve(p, {0.5, 0.5});
  EXPECT_EQ(r.status, opt::LocalStatus::evaluation_failed) << r.message;
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.message.find("step size underflow"), std::string::npos) << r.message;
}

INSTANTIATE_TEST_SUITE_P(Local, BothSolvers, ::testing::Values("slsqp", "ipopt"),
                         [](const auto& info) { return info.param; });

TEST(Slsqp, AndIpoptAgreeOnHs71) {
  Hs71 p(false);
  const auto a = opt::NloptSlsqp(tight()).solve(p, {1.0, 5.0, 5.0, 1.0});
  const auto b = opt::IpoptSolver(tight()).solve(p, {1.0, 5.0, 5.0, 1.0});
  EXPECT_NEAR(a.objective, b.objective, 1e-7);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.x[i], b.x[i], 1e-5);
}

TEST(Slsqp, ReportsInfeasibleWhenTheConstraintsCannotBeMet) {
  // x + y = 10 is impossible in [0, 1]²: whatever NLopt says, our re-check must say infeasible.
  class Impossible final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 2; }
    std::size_t n_eq() const override { return 1; }
    std::vector<double> lower() const override { return {0, 0}; }
    std::vector<double> upper() const override { return {1, 1}; }
    opt::Evaluation evaluate(const double* x) const override {
      opt::Evaluation e;
      e.objective = x[0] * x[0] + x[1] * x[1];
      e.eq = {x[0] + x[1] - 10.0};
      return e;
    }
  } p;
  const auto r = opt::NloptSlsqp().solve(p, {0.2, 0.3});
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.status, opt::LocalStatus::success);
  EXPECT_NEAR(r.violation, 8.0, 1e-6);  // best possible: x = y = 1
}

TEST(Ipopt, OutputGoesToTheLogNotTheTerminal) {
  CircleLine p(true);
  opt::LocalOptions o;
  o.log_level = 5;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const auto r = opt::IpoptSolver(o).solve(p, {3.0, -7.0});
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_NE(r.log.find("EXIT"), std::string::npos) << r.log.substr(0, 500);
  o.log_level = 0;
  ::testing::internal::CaptureStdout();
  const auto quiet = opt::IpoptSolver(o).solve(p, {3.0, -7.0});
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(quiet.log, "");
}
