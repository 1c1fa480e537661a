// Order conditions of the Butcher tableaus: for every rooted tree t with |t| ≤ p,
//   Σ_i b_i Φ_i(t) = 1/γ(t)
// (Butcher; Hairer–Nørsett–Wanner I §II.2), evaluated in long double on the double
// coefficients. Trees are generated here, independently of the tableaus: 1, 1, 2, 4, 9, 20,
// 48, 115, 286 trees of orders 1..9 (OEIS A000081 — checked below).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "integrators/rk/tableaus.hpp"

namespace trajopt::integrators::rk {
namespace {

struct Tree {
  int order;
  std::vector<int> children;  // indices into the tree list, non-increasing
  long double gamma;
};

// All rooted trees up to order n_max, each once (children as non-increasing index multisets).
std::vector<Tree> rooted_trees(int n_max) {
  std::vector<Tree> trees;
  std::vector<std::vector<int>> by_order(static_cast<std::size_t>(n_max) + 1);
  trees.push_back({1, {}, 1.0L});
  by_order[1].push_back(0);
  for (int n = 2; n <= n_max; ++n) {
    // multisets of existing trees (all of order < n) with total order n − 1
    std::vector<int> current;
    auto rec = [&](auto&& self, int remaining, int max_index) -> void {
      if (remaining == 0) {
        long double g = n;
        for (int c : current) g *= trees[static_cast<std::size_t>(c)].gamma;
        trees.push_back({n, current, g});
        by_order[static_cast<std::size_t>(n)].push_back(static_cast<int>(trees.size()) - 1);
        return;
      }
      for (int idx = max_index; idx >= 0; --idx) {
        const int o = trees[static_cast<std::size_t>(idx)].order;
        if (o > remaining || o >= n) continue;
        current.push_back(idx);
        self(self, remaining - o, idx);
        current.pop_back();
      }
    };
    const int last = static_cast<int>(trees.size()) - 1;
    rec(rec, n - 1, last);
  }
  return trees;
}

template <class T>
struct Weights {
  // Φ_i(t) for every tree, plus the same with |a| (for a rounding-error bound)
  std::vector<std::vector<long double>> phi, phi_abs;
};

template <class T>
Weights<T> elementary(const std::vector<Tree>& trees) {
  constexpr int s = T::stages;
  Weights<T> w;
  for (const Tree& tr : trees) {
    std::vector<long double> p(s, 1.0L), pa(s, 1.0L);
    for (int c : tr.children) {
      const auto& pc = w.phi[static_cast<std::size_t>(c)];
      const auto& pac = w.phi_abs[static_cast<std::size_t>(c)];
      for (int i = 0; i < s; ++i) {
        long double sum = 0.0L, suma = 0.0L;
        for (int j = 0; j < s; ++j) {
          sum += static_cast<long double>(T::a[i][j]) * pc[static_cast<std::size_t>(j)];
          suma += std::fabs(static_cast<long double>(T::a[i][j])) * pac[static_cast<std::size_t>(j)];
        }
        p[static_cast<std::size_t>(i)] *= sum;
        pa[static_cast<std::size_t>(i)] *= suma;
      }
    }
    w.phi.push_back(p);
    w.phi_abs.push_back(pa);
  }
  return w;
}

// max over trees of order ≤ p of |Σ b Φ − 1/γ| minus an allowance for the rounding of the
// coefficients to double (≤ 2^-53 relative each; the allowance is 32·eps·Σ|b||Φ|(|a|)).
template <class T>
void expect_order(const double (&b)[T::stages], int p, long double extra_abs) {
  const auto trees = rooted_trees(p);
  const auto w = elementary<T>(trees);
  const long double eps = std::numeric_limits<double>::epsilon();
  long double worst = 0.0L;
  for (std::size_t k = 0; k < trees.size(); ++k) {
    long double sum = 0.0L, bound = 0.0L;
    for (int i = 0; i < T::stages; ++i) {
      sum += static_cast<long double>(b[i]) * w.phi[k][static_cast<std::size_t>(i)];
      bound += std::fabs(static_cast<long double>(b[i])) * w.phi_abs[k][static_cast<std::size_t>(i)];
    }
    const long double res = std::fabs(sum - 1.0L / trees[k].gamma);
    worst = std::max(worst, res);
    EXPECT_LE(static_cast<double>(res), static_cast<double>(32.0L * eps * bound + extra_abs))
        << T::name << ": tree #" << k << " of order " << trees[k].order;
  }
  // the conditions are met to ~1e-15 (the brief's target)
  EXPECT_LT(static_cast<double>(worst), 1e-14) << T::name << " order " << p;
}

// The method is not of order p + 1: some condition of order p + 1 fails clearly.
template <class T>
void expect_not_order(const double (&b)[T::stages], int p1) {
  const auto trees = rooted_trees(p1);
  const auto w = elementary<T>(trees);
  long double worst = 0.0L;
  for (std::size_t k = 0; k < trees.size(); ++k) {
    if (trees[k].order != p1) continue;
    long double sum = 0.0L;
    for (int i = 0; i < T::stages; ++i)
      sum += static_cast<long double>(b[i]) * w.phi[k][static_cast<std::size_t>(i)];
    worst = std::max(worst, std::fabs(sum - 1.0L / trees[k].gamma));
  }
  EXPECT_GT(static_cast<double>(worst), 1e-8) << T::name << " unexpectedly of order " << p1;
}

template <class T>
void expect_structure() {
  for (int i = 0; i < T::stages; ++i) {
    long double row = 0.0L, row_abs = 0.0L;
    for (int j = 0; j < T::stages; ++j) {
      row += T::a[i][j];
      row_abs += std::fabs(static_cast<long double>(T::a[i][j]));
      if (j >= i) {
        EXPECT_EQ(T::a[i][j], 0.0) << T::name << " not explicit at " << i << "," << j;
      }
    }
    // allowance: each a_ij and c_i is a rational rounded to double (≤ eps/2 relative)
    const double eps = std::numeric_limits<double>::epsilon();
    EXPECT_NEAR(static_cast<double>(row), T::c[i],
                eps * (static_cast<double>(row_abs) + std::fabs(T::c[i])))
        << T::name << " c_" << i << " ≠ Σ_j a_ij";
  }
}

TEST(RootedTrees, CountsMatchA000081) {
  const auto trees = rooted_trees(9);
  const int expected[] = {0, 1, 1, 2, 4, 9, 20, 48, 115, 286};
  std::vector<int> count(10, 0);
  for (const auto& t : trees) ++count[static_cast<std::size_t>(t.order)];
  for (int n = 1; n <= 9; ++n) EXPECT_EQ(count[static_cast<std::size_t>(n)], expected[n]) << n;
}

TEST(RootedTrees, DensityOfKnownTrees) {
  const auto trees = rooted_trees(4);
  // order-4 trees: γ ∈ {4·1·1·1 (bushy) = 4, 8, 12, 24 (tall)}
  std::vector<long double> g;
  for (const auto& t : trees)
    if (t.order == 4) g.push_back(t.gamma);
  std::sort(g.begin(), g.end());
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0], 4.0L);
  EXPECT_EQ(g[1], 8.0L);
  EXPECT_EQ(g[2], 12.0L);
  EXPECT_EQ(g[3], 24.0L);
}

TEST(Tableau, RK4) {
  expect_structure<RK4>();
  expect_order<RK4>(RK4::b, 4, 0.0L);
  expect_not_order<RK4>(RK4::b, 5);
}

TEST(Tableau, RKF45) {
  expect_structure<RKF45>();
  expect_order<RKF45>(RKF45::b, 5, 0.0L);
  expect_not_order<RKF45>(RKF45::b, 6);
  expect_order<RKF45>(RKF45::bhat, 4, 0.0L);
  expect_not_order<RKF45>(RKF45::bhat, 5);
}

TEST(Tableau, RKF78) {
  expect_structure<RKF78>();
  expect_order<RKF78>(RKF78::b, 8, 0.0L);
  expect_not_order<RKF78>(RKF78::b, 9);
  expect_order<RKF78>(RKF78::bhat, 7, 0.0L);
  expect_not_order<RKF78>(RKF78::bhat, 8);
}

TEST(Tableau, DOPRI87) {
  expect_structure<DOPRI87>();
  // The published rationals approximate irrational coefficients to ~1e-18 (allowance below).
  expect_order<DOPRI87>(DOPRI87::b, 8, 1e-17L);
  expect_not_order<DOPRI87>(DOPRI87::b, 9);
  expect_order<DOPRI87>(DOPRI87::bhat, 7, 1e-17L);
  expect_not_order<DOPRI87>(DOPRI87::bhat, 8);
}

}  // namespace
}  // namespace trajopt::integrators::rk
