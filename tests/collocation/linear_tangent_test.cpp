// Collocation against an optimum known independently: the minimum-time ascent of a point with
// constant thrust acceleration a over a flat Earth in uniform gravity g, in vacuum, to altitude
// y_f with horizontal speed V and no vertical speed (x_f free). Its optimal steering is the
// linear tangent law tan θ = tan θ₀ − c t (Bryson & Ho §2.7); the reference (θ₀, c, t_f) comes
// from shooting that law (RK4, 20000 steps) onto the three final conditions by Newton.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>

#include "collocation/derivative_check.hpp"
#include "collocation/nlp.hpp"
#include "collocation/refine.hpp"
#include "core/scalar.hpp"

namespace trajopt::collocation {
namespace {

constexpr double g = 1.0, acc = 3.0, yf = 1.0, vf = 3.0;

// x = (x, y, vx, vy), u = (θ).
struct FlatRhs {
  template <class S>
  void operator()(const S& /*t*/, const S* x, const S* u, S* f) const {
    f[0] = x[2];
    f[1] = x[3];
    f[2] = acc * sm::cos(u[0]);
    f[3] = acc * sm::sin(u[0]) - g;
  }
};
class FlatDynamics final : public PhaseDynamics {
 public:
  int states() const override { return 4; }
  int controls() const override { return 1; }
  void evaluate(double t, const double* x, const double* u, double* f, double* jac) const override {
    evaluate_with_duals<4, 1>(FlatRhs{}, t, x, u, f, jac);
  }
};

class FinalConditions final : public FinalConstraints {
 public:
  int size() const override { return 3; }
  double lower(int r) const override { return target(r); }
  double upper(int r) const override { return target(r); }
  void evaluate(const double* x, double* g, double* jac) const override {
    g[0] = x[1];
    g[1] = x[2];
    g[2] = x[3];
    if (!jac) return;
    std::fill(jac, jac + 12, 0.0);
    jac[0 * 4 + 1] = jac[1 * 4 + 2] = jac[2 * 4 + 3] = 1.0;
  }
  static double target(int r) { return r == 0 ? yf : r == 1 ? vf : 0.0; }
};

// The final (y, vx, vy) of the linear tangent law with (θ₀, c) over t_f.
std::array<double, 3> shoot(double theta0, double c, double tf) {
  const int steps = 20000;
  const double h = tf / steps;
  std::array<double, 4> x{0, 0, 0, 0};
  auto f = [&](double t, const std::array<double, 4>& s) {
    const double th = std::atan(std::tan(theta0) - c * t);
    return std::array<double, 4>{s[2], s[3], acc * std::cos(th), acc * std::sin(th) - g};
  };
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    auto add = [](std::array<double, 4> a, const std::array<double, 4>& b, double w) {
      for (int i = 0; i < 4; ++i) a[i] += w * b[i];
      return a;
    };
    const auto k1 = f(t, x), k2 = f(t + h / 2, add(x, k1, h / 2)), k3 = f(t + h / 2, add(x, k2, h / 2)),
               k4 = f(t + h, add(x, k3, h));
    for (int i = 0; i < 4; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return {x[1] - yf, x[2] - vf, x[3]};
}

struct Reference {
  double theta0, c, tf;
};
Reference shooting_reference() {
  std::array<double, 3> p{1.0, 1.3, 1.6};
  auto norm2 = [](const std::array<double, 3>& r) { return r[0] * r[0] + r[1] * r[1] + r[2] * r[2]; };
  for (int it = 0; it < 30; ++it) {
    const auto r = shoot(p[0], p[1], p[2]);
    double J[3][3];
    for (int j = 0; j < 3; ++j) {
      auto q = p, m = p;
      const double d = 1e-6;
      q[j] += d;
      m[j] -= d;
      const auto rq = shoot(q[0], q[1], q[2]), rm = shoot(m[0], m[1], m[2]);
      for (int i = 0; i < 3; ++i) J[i][j] = (rq[i] - rm[i]) / (2 * d);
    }
    // Cramer's rule
    auto det = [](double A[3][3]) {
      return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
             A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    };
    const double D = det(J);
    std::array<double, 3> dp{};
    for (int j = 0; j < 3; ++j) {
      double A[3][3];
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) A[i][k] = k == j ? -r[i] : J[i][k];
      dp[j] = det(A) / D;
    }
    // damped: halve the step until the residual falls
    double step = 1.0;
    std::array<double, 3> q{};
    for (int h = 0; h < 30; ++h, step *= 0.5) {
      for (int j = 0; j < 3; ++j) q[j] = p[j] + step * dp[j];
      const auto rq = shoot(q[0], q[1], q[2]);
      if (std::isfinite(norm2(rq)) && norm2(rq) < norm2(r)) break;
    }
    p = q;
    if (std::abs(dp[0]) + std::abs(dp[1]) + std::abs(dp[2]) < 1e-13) break;
  }
  return {p[0], p[1], p[2]};
}

Problem flat_problem(int intervals) {
  Problem p;
  p.states = 4;
  p.controls = 1;
  p.times = {{0.0, false, 0, 0}, {1.5, true, 0.1, 10.0}};
  Phase ph;
  ph.name = "ascent";
  ph.dynamics = std::make_shared<FlatDynamics>();
  ph.mesh = Mesh::uniform(intervals);
  const double inf = std::numeric_limits<double>::infinity();
  ph.state_lower.assign(4, -inf);
  ph.state_upper.assign(4, inf);
  ph.control_lower = {-1.5};
  ph.control_upper = {1.5};
  p.phases.push_back(ph);
  p.initial_state = {0, 0, 0, 0};
  p.final_constraints = std::make_shared<FinalConditions>();
  p.objective_weights = {0, 0, 0, 0};
  p.objective_time_weight = 1.0;
  p.state_scale = {1, 1, 1, 1};
  p.control_scale = {1};
  return p;
}

// States on a straight line from the start to the target, θ from 60° to 0°.
Solution crude_guess(const Problem& p) {
  Solution s;
  s.times = {0.0, 1.5};
  PhaseSolution ph;
  const auto& m = p.phases[0].mesh;
  for (int j = 0; j < m.points(); ++j) {
    const double t = m.point_tau(j);
    ph.x.insert(ph.x.end(), {0.5 * t, yf * t, vf * t, 0.0});
    ph.u.push_back((1.0 - t) * 1.0);
  }
  s.phases.push_back(ph);
  return s;
}

TEST(Collocation, FlatEarthMinimumTimeAscentFollowsTheLinearTangentLaw) {
  const Reference ref = shooting_reference();
  ASSERT_LT(std::abs(shoot(ref.theta0, ref.c, ref.tf)[0]), 1e-10);
  const Problem p = flat_problem(10);
  RefineSettings set;
  set.error_tolerance = 1e-9;
  set.objective_tolerance = 1e-9;
  const RefineResult r = refine(p, crude_guess(p), set);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_NEAR(r.solution.times[1], ref.tf, 1e-8);
  // θ at every node against the law flown by the shooting reference
  const auto& m = r.problem.phases[0].mesh;
  double worst = 0;
  for (int j = 0; j < m.points(); ++j) {
    const double t = m.point_tau(j) * r.solution.times[1];
    worst = std::max(worst, std::abs(r.solution.phases[0].u[j] - std::atan(std::tan(ref.theta0) - ref.c * t)));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(r.log.size(), 1u);  // the mesh was refined at least once
}

// Every Jacobian entry of the NLP (defects with the free final time, final constraints) against
// central differences of the constraint values, at a point off the solution.
TEST(Collocation, NlpJacobianEqualsCentralDifferences) {
  const Problem p = flat_problem(6);
  Solution s = crude_guess(p);
  for (std::size_t j = 0; j < s.phases[0].u.size(); ++j) s.phases[0].u[j] += 0.1 * std::sin(3.0 * j);
  const Nlp nlp(p, s);
  const JacobianCheck c = check_jacobian(nlp, nlp.start());
  EXPECT_GT(c.entries, 0);
  EXPECT_LT(c.max_rel_error, 1e-8) << "row " << c.worst_row << " col " << c.worst_col << " exact " << c.worst_exact
                                   << " fd " << c.worst_fd;
  EXPECT_EQ(c.outside, 0);
}

}  // namespace
}  // namespace trajopt::collocation
