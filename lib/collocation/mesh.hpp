#pragma once
// The mesh of one phase: interval boundaries as fractions τ ∈ [0, 1] of the phase duration,
// τ_0 = 0 < τ_1 < … < τ_K = 1. Hermite–Simpson collocation puts a point at every node and at
// every interval midpoint: 2K + 1 points, point 2k = node k, point 2k + 1 = midpoint of k.
#include <stdexcept>
#include <vector>

namespace trajopt::collocation {

struct Mesh {
  std::vector<double> tau{0.0, 1.0};

  static Mesh uniform(int intervals) {
    if (intervals < 1) throw std::invalid_argument("mesh: at least one interval");
    Mesh m;
    m.tau.resize(static_cast<std::size_t>(intervals) + 1);
    for (int k = 0; k <= intervals; ++k) m.tau[static_cast<std::size_t>(k)] = static_cast<double>(k) / intervals;
    return m;
  }
  int intervals() const { return static_cast<int>(tau.size()) - 1; }
  int points() const { return 2 * intervals() + 1; }
  // τ of collocation point j.
  double point_tau(int j) const {
    const auto k = static_cast<std::size_t>(j / 2);
    return j % 2 == 0 ? tau[k] : 0.5 * (tau[k] + tau[k + 1]);
  }
  // Interval k split into pieces[k] equal parts (1: unchanged).
  Mesh split(const std::vector<int>& pieces) const {
    Mesh m;
    m.tau.assign(1, 0.0);
    for (int k = 0; k < intervals(); ++k) {
      const int n = pieces[static_cast<std::size_t>(k)];
      const double a = tau[static_cast<std::size_t>(k)], b = tau[static_cast<std::size_t>(k) + 1];
      for (int i = 1; i <= n; ++i) m.tau.push_back(i == n ? b : a + (b - a) * i / n);
    }
    return m;
  }
  // The interval holding τ (the last one for τ = 1).
  int interval_of(double t) const {
    int k = 0;
    while (k + 1 < intervals() && t >= tau[static_cast<std::size_t>(k) + 1]) ++k;
    return k;
  }
};

}  // namespace trajopt::collocation
