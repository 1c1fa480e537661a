#pragma once
// Small problems with known optima for the optimiser tests.
#include <atomic>
#include <cmath>
#include <numbers>
#include <vector>

#include "optimise/problem.hpp"

namespace trajopt::optimise::testing {

// Box-bounded unconstrained problem from f and ∇f.
class BoxProblem : public Problem {
 public:
  BoxProblem(std::size_t n, double lo, double hi) : n_(n), lo_(lo), hi_(hi) {}
  std::size_t dimension() const override { return n_; }
  std::vector<double> lower() const override { return std::vector<double>(n_, lo_); }
  std::vector<double> upper() const override { return std::vector<double>(n_, hi_); }
  Evaluation evaluate(const double* x) const override {
    Evaluation e;
    e.objective = f(x);
    return e;
  }
  bool has_gradient() const override { return true; }
  bool gradient(const double* x, Gradient& g) const override {
    g.objective.assign(n_, 0.0);
    g.jacobian.clear();
    df(x, g.objective.data());
    return true;
  }
  virtual double f(const double* x) const = 0;
  virtual void df(const double* x, double* g) const = 0;

 protected:
  std::size_t n_;
  double lo_, hi_;
};

// Rastrigin: 10n + Σ (x² − 10 cos 2πx) on [−5.12, 5.12]^n, global minimum 0 at x = 0.
class Rastrigin final : public BoxProblem {
 public:
  explicit Rastrigin(std::size_t n) : BoxProblem(n, -5.12, 5.12) {}
  double f(const double* x) const override {
    double s = 10.0 * static_cast<double>(n_);
    for (std::size_t i = 0; i < n_; ++i) s += x[i] * x[i] - 10.0 * std::cos(2.0 * std::numbers::pi * x[i]);
    return s;
  }
  void df(const double* x, double* g) const override {
    for (std::size_t i = 0; i < n_; ++i) g[i] = 2.0 * x[i] + 20.0 * std::numbers::pi * std::sin(2.0 * std::numbers::pi * x[i]);
  }
};

// Schwefel 2.26: 418.9829 n − Σ x sin √|x| on [−500, 500]^n, global minimum at x_i = 420.9687
// (f ≈ 1.3e-5·n because 418.9829 is the rounded value of the per-variable optimum).
class Schwefel final : public BoxProblem {
 public:
  explicit Schwefel(std::size_t n) : BoxProblem(n, -500.0, 500.0) {}
  double f(const double* x) const override {
    double s = 418.9829 * static_cast<double>(n_);
    for (std::size_t i = 0; i < n_; ++i) s -= x[i] * std::sin(std::sqrt(std::fabs(x[i])));
    return s;
  }
  void df(const double* x, double* g) const override {
    for (std::size_t i = 0; i < n_; ++i) {
      const double r = std::sqrt(std::fabs(x[i]));
      g[i] = -(std::sin(r) + 0.5 * r * std::cos(r));  // d/dx [x sin √|x|] = sin r + (r/2) cos r
    }
  }
};

// Levy: w = 1 + (x − 1)/4; sin²(πw₁) + Σ_{i<n} (wᵢ−1)²[1 + 10 sin²(πwᵢ + 1)]
//        + (w_n − 1)²[1 + sin²(2πw_n)] on [−10, 10]^n, global minimum 0 at x = 1.
class Levy final : public BoxProblem {
 public:
  explicit Levy(std::size_t n) : BoxProblem(n, -10.0, 10.0) {}
  double f(const double* x) const override {
    using std::numbers::pi;
    auto w = [&](std::size_t i) { return 1.0 + (x[i] - 1.0) / 4.0; };
    double s = std::pow(std::sin(pi * w(0)), 2);
    for (std::size_t i = 0; i + 1 < n_; ++i)
      s += (w(i) - 1) * (w(i) - 1) * (1.0 + 10.0 * std::pow(std::sin(pi * w(i) + 1.0), 2));
    const double wn = w(n_ - 1);
    s += (wn - 1) * (wn - 1) * (1.0 + std::pow(std::sin(2.0 * pi * wn), 2));
    return s;
  }
  void df(const double* x, double* g) const override {
    using std::numbers::pi;
    // d/dx = d/dw · 1/4
    for (std::size_t i = 0; i < n_; ++i) g[i] = 0.0;
    auto w = [&](std::size_t i) { return 1.0 + (x[i] - 1.0) / 4.0; };
    g[0] += 2.0 * std::sin(pi * w(0)) * std::cos(pi * w(0)) * pi;
    for (std::size_t i = 0; i + 1 < n_; ++i) {
      const double wi = w(i), s = std::sin(pi * wi + 1.0), c = std::cos(pi * wi + 1.0);
      g[i] += 2.0 * (wi - 1) * (1.0 + 10.0 * s * s) + (wi - 1) * (wi - 1) * 20.0 * s * c * pi;
    }
    const double wn = w(n_ - 1), s = std::sin(2.0 * pi * wn), c = std::cos(2.0 * pi * wn);
    g[n_ - 1] += 2.0 * (wn - 1) * (1.0 + s * s) + (wn - 1) * (wn - 1) * 2.0 * s * c * 2.0 * pi;
    for (std::size_t i = 0; i < n_; ++i) g[i] *= 0.25;
  }
};

// minimise x² + y² subject to x + y = 1: Lagrange gives x = y = 1/2, f = 1/2.
class CircleLine final : public Problem {
 public:
  explicit CircleLine(bool analytic) : analytic_(analytic) {}
  std::size_t dimension() const override { return 2; }
  std::size_t n_eq() const override { return 1; }
  std::vector<double> lower() const override { return {-10.0, -10.0}; }
  std::vector<double> upper() const override { return {10.0, 10.0}; }
  Evaluation evaluate(const double* x) const override {
    Evaluation e;
    e.objective = x[0] * x[0] + x[1] * x[1];
    e.eq = {x[0] + x[1] - 1.0};
    return e;
  }
  bool has_gradient() const override { return analytic_; }
  bool gradient(const double* x, Gradient& g) const override {
    g.objective = {2.0 * x[0], 2.0 * x[1]};
    g.jacobian = {1.0, 1.0};
    return true;
  }

 private:
  bool analytic_;
};

// Hock & Schittkowski (1981) problem 71: min x1 x4 (x1 + x2 + x3) + x3
// s.t. x1 x2 x3 x4 >= 25, x1² + x2² + x3² + x4² = 40, 1 <= x <= 5, x0 = (1, 5, 5, 1).
// Published optimum f* = 17.0140173 at (1, 4.74299963, 3.82114998, 1.37940829)
// (Hock & Schittkowski 1981; also the reference output of Ipopt's hs071 example).
class Hs71 final : public Problem {
 public:
  explicit Hs71(bool analytic) : analytic_(analytic) {}
  std::size_t dimension() const override { return 4; }
  std::size_t n_eq() const override { return 1; }
  std::size_t n_ineq() const override { return 1; }
  std::vector<double> lower() const override { return std::vector<double>(4, 1.0); }
  std::vector<double> upper() const override { return std::vector<double>(4, 5.0); }
  Evaluation evaluate(const double* x) const override {
    Evaluation e;
    e.objective = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    e.eq = {x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3] - 40.0};
    e.ineq = {25.0 - x[0] * x[1] * x[2] * x[3]};
    return e;
  }
  bool has_gradient() const override { return analytic_; }
  bool gradient(const double* x, Gradient& g) const override {
    g.objective = {x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1.0, x[0] * (x[0] + x[1] + x[2])};
    g.jacobian = {2 * x[0], 2 * x[1], 2 * x[2], 2 * x[3],
                  -x[1] * x[2] * x[3], -x[0] * x[2] * x[3], -x[0] * x[1] * x[3], -x[0] * x[1] * x[2]};
    return true;
  }

 private:
  bool analytic_;
};

}  // namespace trajopt::optimise::testing
