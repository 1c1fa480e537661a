#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "optimise/ipopt_solver.hpp"
#include "optimise/mbh.hpp"
#include "optimise/nlopt_slsqp.hpp"
#include "test_problems.hpp"

namespace opt = trajopt::optimise;
using opt::testing::Levy;
using opt::testing::Rastrigin;
using opt::testing::Schwefel;

namespace {

opt::NloptSlsqp slsqp() {
  opt::LocalOptions o;
  o.xtol_rel = 1e-10;
  o.ftol_rel = 1e-12;
  return opt::NloptSlsqp(o);
}

struct Case {
  const char* name;
  double perturb;
  std::size_t max_hops;
  double target;
};

opt::MbhResult run(const opt::Problem& p, const opt::LocalSolver& local, opt::MbhOptions o) {
  return opt::Mbh(local, std::move(o)).evolve(p);
}

bool same_result(const opt::MbhResult& a, const opt::MbhResult& b) {
  if (a.x.size() != b.x.size() || a.log.size() != b.log.size()) return false;
  if (std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) != 0) return false;
  if (a.objective != b.objective || a.evaluations != b.evaluations || a.hops != b.hops) return false;
  for (std::size_t i = 0; i < a.log.size(); ++i) {
    const auto &r = a.log[i], &s = b.log[i];
    if (r.hop != s.hop || r.chain != s.chain || r.start_objective != s.start_objective ||
        r.local_objective != s.local_objective || r.best_objective != s.best_objective ||
        r.local_evaluations != s.local_evaluations || r.accepted != s.accepted)
      return false;
  }
  return true;
}

}  // namespace

// Global minima within a stated hop budget, fixed seeds. `target_objective` ends a chain once
// it holds the global minimum; the assertions are on the value and the location. The settings
// come from a sweep over 20 seeds (DISABLED_SuccessRates below reproduces it): each budget is
// several times the mean hops-to-target measured there, and every setting succeeded 20/20.
struct Setting {
  opt::Perturbation kind;
  double perturb;
  unsigned stop;
  std::size_t max_hops;
  double target;
};

opt::MbhResult solve_to_target(const opt::Problem& p, const Setting& s, std::uint64_t seed) {
  const auto local = slsqp();
  opt::MbhOptions o;
  o.perturbation = s.kind;
  o.perturb = {s.perturb};
  o.stop = s.stop;
  o.max_hops = s.max_hops;
  o.seed = seed;
  o.target_objective = s.target;
  return run(p, local, o);
}

// Rastrigin's minima sit on the integer lattice with basins ±0.5 wide: a uniform hop must
// move one coordinate by ~1 while leaving the others in their basins, hence the long funnels.
const Setting kRastrigin5Uniform{opt::Perturbation::uniform, 0.1, 50, 3000, 1e-8};          // 20/20, mean 409 hops
const Setting kRastrigin5Pareto{opt::Perturbation::bipolar_pareto, 0.02, 50, 1000, 1e-8};   // 20/20, mean 101
const Setting kRastrigin10Pareto{opt::Perturbation::bipolar_pareto, 0.02, 200, 2000, 1e-8}; // 20/20, mean 263
// Schwefel's optimum is near a corner (420.97 of 500), far from the second best (−302.5).
const Setting kSchwefel5Cauchy{opt::Perturbation::cauchy, 0.2, 200, 1000, 1e-3};  // 20/20, mean 100
const Setting kLevyUniform{opt::Perturbation::uniform, 0.1, 10, 300, 1e-10};      // 5-D mean 6, 10-D mean 15

TEST(Mbh, Rastrigin5D) {
  Rastrigin p(5);
  for (const Setting& s : {kRastrigin5Uniform, kRastrigin5Pareto}) {
    const auto r = solve_to_target(p, s, 1);
    EXPECT_EQ(r.status, opt::MbhStatus::target_reached) << r.brief_report();
    EXPECT_LT(r.objective, 1e-8);
    for (double xi : r.x) EXPECT_NEAR(xi, 0.0, 1e-5);
  }
}

TEST(Mbh, Rastrigin10D) {
  Rastrigin p(10);
  const auto r = solve_to_target(p, kRastrigin10Pareto, 1);
  EXPECT_EQ(r.status, opt::MbhStatus::target_reached) << r.brief_report();
  for (double xi : r.x) EXPECT_NEAR(xi, 0.0, 1e-5);
}

TEST(Mbh, Schwefel5D) {
  Schwefel p(5);
  const auto r = solve_to_target(p, kSchwefel5Cauchy, 1);
  // f* = 418.9829·5 − 5·418.98288727 ≈ 6.4e-5 (418.9829 is the rounded per-variable optimum)
  EXPECT_EQ(r.status, opt::MbhStatus::target_reached) << r.brief_report();
  EXPECT_NEAR(r.objective, 5 * (418.9829 - 418.98288727), 1e-6);
  for (double xi : r.x) EXPECT_NEAR(xi, 420.9687, 1e-3);
}

TEST(Mbh, Levy5DAnd10D) {
  for (std::size_t n : {5u, 10u}) {
    Levy p(n);
    const auto r = solve_to_target(p, kLevyUniform, 1);
    EXPECT_EQ(r.status, opt::MbhStatus::target_reached) << n << "-D: " << r.brief_report();
    for (double xi : r.x) EXPECT_NEAR(xi, 1.0, 1e-5);
  }
}

TEST(Mbh, WithoutTargetRunsTheWholeBudgetAndKeepsTheBest) {
  Levy p(5);
  const auto local = slsqp();
  opt::MbhOptions o;
  o.perturb = {kLevyUniform.perturb};
  o.stop = kLevyUniform.stop;
  o.max_hops = 40;
  o.seed = 1;
  const auto r = run(p, local, o);
  EXPECT_EQ(r.status, opt::MbhStatus::hop_limit);
  EXPECT_EQ(r.hops, 40u);
  EXPECT_GE(r.funnels, 2u);  // stop = 10 non-improving hops end a funnel: restarts happened
  EXPECT_LT(r.objective, 1e-10);
}

TEST(Mbh, SameSeedSameResultWhateverTheThreads) {
  Rastrigin p(6);
  const auto local = slsqp();
  opt::MbhOptions o;
  o.perturb = {0.1};
  o.stop = 4;
  o.max_hops = 60;
  o.chains = 3;
  o.seed = 42;
  o.threads = 1;
  const auto a = run(p, local, o);
  const auto b = run(p, local, o);
  o.threads = 2;
  const auto c = run(p, local, o);
  EXPECT_EQ(a.hops, 60u);
  EXPECT_EQ(a.log.size(), 60u);
  EXPECT_TRUE(same_result(a, b));
  EXPECT_TRUE(same_result(a, c));
  o.seed = 43;  // and the seed does matter
  EXPECT_FALSE(same_result(a, run(p, local, o)));
  // each chain got its share of the hop budget: 20 + 20 + 20
  for (const auto& ch : a.chains) EXPECT_EQ(ch.hops, 20u);
}

TEST(Mbh, IpoptChainsOnTwoThreadsAreReproducible) {
  Rastrigin p(4);
  opt::IpoptSolver local;
  opt::MbhOptions o;
  o.perturb = {0.1};
  o.max_hops = 16;
  o.chains = 2;
  o.threads = 2;
  o.seed = 5;
  const auto a = run(p, local, o);
  o.threads = 1;
  const auto b = run(p, local, o);
  EXPECT_TRUE(same_result(a, b));
  EXPECT_TRUE(a.feasible);
}

TEST(Mbh, StopFlagEndsTheRunWithTheBestSoFar) {
  Rastrigin p(5);
  const auto local = slsqp();
  std::atomic<bool> flag{false};
  opt::MbhOptions o;
  o.max_hops = 1000;
  o.chains = 2;
  o.threads = 2;
  o.stop_flag = &flag;
  opt::Mbh mbh(local, o);
  std::size_t calls = 0;
  double last_best = 0;
  mbh.set_progress([&](const opt::MbhProgress& pr) {
    ++calls;
    last_best = pr.best_objective;
    EXPECT_GT(pr.evaluations, 0u);
    EXPECT_GE(pr.eta_s, 0.0);
    if (pr.hops >= 7) flag = true;  // what the SIGINT handler will do
  });
  const auto r = mbh.evolve(p);
  EXPECT_EQ(r.status, opt::MbhStatus::interrupted);
  EXPECT_LT(r.hops, 12u);  // at most the hop in flight per chain after the flag
  EXPECT_EQ(calls, r.hops);
  EXPECT_EQ(r.x.size(), 5u);
  EXPECT_DOUBLE_EQ(r.objective, p.f(r.x.data()));
  EXPECT_LE(r.objective, last_best);
}

TEST(Mbh, EvaluationFailuresInPartOfTheDomainDoNotStopTheSearch) {
  // Sphere around 0.3 in [−1, 1]^3 whose evaluation fails (a "propagation failure") whenever
  // x0 > 0.6: MBH must log those local solves, go on, and still find the minimum.
  class PartlyFailing final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 3; }
    std::vector<double> lower() const override { return std::vector<double>(3, -1.0); }
    std::vector<double> upper() const override { return std::vector<double>(3, 1.0); }
    opt::Evaluation evaluate(const double* x) const override {
      if (x[0] > 0.6) return opt::Evaluation::failure("propagation failed: crashed into Mars", 1e6, 0, 0);
      opt::Evaluation e;
      e.objective = 0;
      for (int i = 0; i < 3; ++i) e.objective += (x[i] - 0.3) * (x[i] - 0.3);
      return e;
    }
  } p;
  const auto local = slsqp();
  opt::MbhOptions o;
  o.perturb = {0.5};
  o.stop = 3;
  o.max_hops = 40;
  o.seed = 3;
  const auto r = run(p, local, o);
  EXPECT_EQ(r.hops, 40u);
  EXPECT_EQ(r.status, opt::MbhStatus::hop_limit);
  std::size_t failed = 0;
  for (const auto& row : r.log)
    if (row.local_status == opt::LocalStatus::evaluation_failed) {
      ++failed;
      EXPECT_NE(row.message.find("crashed into Mars"), std::string::npos);
    }
  EXPECT_GT(failed, 0u);
  EXPECT_TRUE(r.feasible);
  EXPECT_LT(r.objective, 1e-12);
}

TEST(Mbh, BudgetsAndLogRows) {
  opt::testing::Hs71 p(true);
  const auto local = slsqp();
  opt::MbhOptions o;
  o.max_hops = 1000;
  o.max_evaluations = 300;
  o.chains = 2;
  o.seed = 9;
  const auto r = run(p, local, o);
  EXPECT_EQ(r.status, opt::MbhStatus::evaluation_limit);
  // each chain stops once its share (150) is used; the last local solve may overrun by at most
  // one finite-difference sweep + re-check — here gradients are analytic, so by 1
  for (const auto& ch : r.chains) EXPECT_LE(ch.evaluations, 151u);
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  std::size_t hop = 0;
  for (const auto& row : r.log) {
    if (row.chain == 0) {
      EXPECT_EQ(row.hop, ++hop);
    }
    EXPECT_GE(row.local_evaluations, 1u);
    EXPECT_GE(row.wall_s, 0.0);
  }
  // the log's best column is monotone within a chain (monotonic basin hopping)
  for (std::size_t i = 1; i < r.log.size(); ++i)
    if (r.log[i].chain == r.log[i - 1].chain && r.log[i].best_feasible && r.log[i - 1].best_feasible) {
      EXPECT_LE(r.log[i].best_objective, r.log[i - 1].best_objective);
    }
}

TEST(Mbh, RejectsUnusableOptions) {
  Rastrigin p(3);
  const auto local = slsqp();
  opt::MbhOptions o;
  o.perturb = {0.1, 0.2};  // neither 1 nor 3 values
  EXPECT_THROW(run(p, local, o), std::invalid_argument);
  opt::testing::CircleLine unbounded_ok(true);  // finite bounds: fine
  o.perturb = {0.1};
  o.max_hops = 2;
  EXPECT_NO_THROW(run(unbounded_ok, local, o));
}

// Success rates over many seeds (not part of the fast suite):
//   ./test_optimise --gtest_also_run_disabled_tests --gtest_filter='*SuccessRates*'
TEST(Mbh, DISABLED_SuccessRates) {
  struct Bench {
    const char* name;
    std::unique_ptr<opt::Problem> p;
    Setting s;
  };
  std::vector<Bench> benches;
  benches.push_back({"rastrigin5/uniform", std::make_unique<Rastrigin>(5), kRastrigin5Uniform});
  benches.push_back({"rastrigin5/pareto", std::make_unique<Rastrigin>(5), kRastrigin5Pareto});
  benches.push_back({"rastrigin10/pareto", std::make_unique<Rastrigin>(10), kRastrigin10Pareto});
  benches.push_back({"schwefel5/cauchy", std::make_unique<Schwefel>(5), kSchwefel5Cauchy});
  benches.push_back({"levy5/uniform", std::make_unique<Levy>(5), kLevyUniform});
  benches.push_back({"levy10/uniform", std::make_unique<Levy>(10), kLevyUniform});
  for (auto& b : benches) {
    int ok = 0;
    std::size_t hops = 0, evals = 0, max_hops = 0;
    const int seeds = 20;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto r = solve_to_target(*b.p, b.s, static_cast<std::uint64_t>(seed));
      if (r.status == opt::MbhStatus::target_reached) {
        ++ok;
        hops += r.hops;
        evals += r.evaluations;
        max_hops = std::max(max_hops, r.hops);
      }
    }
    std::printf("%-20s budget %5zu hops: success %2d/%d, hops mean %6.1f max %5zu, evaluations mean %8.1f\n",
                b.name, b.s.max_hops, ok, seeds, ok ? double(hops) / ok : 0.0, max_hops,
                ok ? double(evals) / ok : 0.0);
  }
}

// Rosenbrock in 3-D where every evaluation sleeps 2 ms (and adds that to `slept_us` if given).
class SlowRosenbrock final : public opt::Problem {
 public:
  explicit SlowRosenbrock(std::atomic<long>* slept_us = nullptr) : slept_us_(slept_us) {}
  std::size_t dimension() const override { return 3; }
  std::vector<double> lower() const override { return std::vector<double>(3, -2.0); }
  std::vector<double> upper() const override { return std::vector<double>(3, 2.0); }
  opt::Evaluation evaluate(const double* x) const override {
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (slept_us_)
      *slept_us_ += std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
    opt::Evaluation e;
    e.objective = 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2) +
                  100 * std::pow(x[2] - x[1] * x[1], 2) + std::pow(1 - x[1], 2);
    return e;
  }

 private:
  std::atomic<long>* slept_us_;
};

TEST(Mbh, WallTimeLimitCutsInsideALocalSolve) {
  // SLSQP needs dozens of iterations on Rosenbrock from a random start (4 evaluations each with
  // forward differences), so a 0.03 s budget (<= 15 evaluations) must end the first local solve
  // from inside.
  const SlowRosenbrock p;
  const auto local = slsqp();
  opt::MbhOptions o;
  o.max_hops = 100000;
  o.max_wall_s = 0.03;
  const auto r = run(p, local, o);
  EXPECT_EQ(r.status, opt::MbhStatus::time_limit);
  EXPECT_LT(r.wall_s, 0.03 + 0.05);  // at most one finite-difference sweep past the deadline
  EXPECT_EQ(r.hops, 1u);
  EXPECT_EQ(r.log.back().local_status, opt::LocalStatus::time_limit);
}

TEST(Mbh, UncountedTimeIsNotChargedToTheWallBudget) {
  // The same budget, but the evaluations' sleep is declared uncounted (as compiling TSI kernels
  // is): the search is then limited by its hops only, and takes far longer than the budget.
  std::atomic<long> slept_us{0};
  const SlowRosenbrock p(&slept_us);
  const auto local = slsqp();
  opt::MbhOptions o;
  o.max_hops = 3;
  o.max_wall_s = 0.03;
  o.uncounted_s = [&slept_us] { return 1e-6 * static_cast<double>(slept_us.load()); };
  const auto r = run(p, local, o);
  EXPECT_EQ(r.status, opt::MbhStatus::hop_limit);
  EXPECT_EQ(r.hops, 3u);
  EXPECT_GT(r.wall_s, 0.03);
  for (const auto& row : r.log) EXPECT_NE(row.local_status, opt::LocalStatus::time_limit);
}

TEST(Mbh, FirstFunnelOfChainZeroStartsAtX0AndFixedVariablesStayFixed) {
  // x² + y² + z² s.t. x + y + z = 1 with z fixed at 0.4 (lower = upper): optimum x = y = 0.3
  class Fixed final : public opt::Problem {
   public:
    std::size_t dimension() const override { return 3; }
    std::size_t n_eq() const override { return 1; }
    std::vector<double> lower() const override { return {-2.0, -2.0, 0.4}; }
    std::vector<double> upper() const override { return {2.0, 2.0, 0.4}; }
    opt::Evaluation evaluate(const double* x) const override {
      opt::Evaluation e;
      e.objective = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
      e.eq = {x[0] + x[1] + x[2] - 1.0};
      return e;
    }
  } p;
  for (int which = 0; which < 2; ++which) {
    std::unique_ptr<opt::LocalSolver> local;
    if (which == 0) local = std::make_unique<opt::NloptSlsqp>();
    else local = std::make_unique<opt::IpoptSolver>();
    opt::MbhOptions o;
    o.max_hops = 6;
    o.x0 = {1.5, -1.0, 0.4};
    const auto r = run(p, *local, o);
    ASSERT_FALSE(r.log.empty());
    EXPECT_NEAR(r.log[0].start_objective, 1.5 * 1.5 + 1.0 + 0.16, 1e-12) << local->name();
    EXPECT_TRUE(r.feasible) << local->name();
    EXPECT_NEAR(r.x[0], 0.3, 1e-5) << local->name();
    EXPECT_NEAR(r.x[1], 0.3, 1e-5) << local->name();
    EXPECT_EQ(r.x[2], 0.4) << local->name();
  }
}

TEST(Mbh, ProgressLineHasTheEssentials) {
  opt::MbhProgress pr;
  pr.hops = 3;
  pr.max_hops = 10;
  pr.evaluations = 120;
  pr.best_objective = 227.5;
  pr.best_feasible = true;
  pr.elapsed_s = 2.0;
  pr.eta_s = 4.5;
  const std::string line = opt::format_progress(pr);
  EXPECT_NE(line.find("3/10"), std::string::npos) << line;
  EXPECT_NE(line.find("227.5 feasible"), std::string::npos) << line;
  EXPECT_NE(line.find("evals 120"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 4.5 s"), std::string::npos) << line;
  // trajopt run shows its objective (GLOM / 100 kg) as GLOM in kg.
  pr.best_objective = 1.4115107;
  const std::string glom = opt::format_progress(pr, {"GLOM", 100.0, "kg"});
  EXPECT_NE(glom.find("best GLOM 141.15107 kg feasible"), std::string::npos) << glom;
}
