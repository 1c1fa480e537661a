#pragma once
// Clamped B-splines in altitude [km] (model family b). A cubic spline with simple
// interior breaks is C2: its third derivative jumps at the breaks, so every break is a switching
// surface of the integrators (docs/model.md §8: never step across a kink).
#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

namespace trajopt::fit {

struct BSpline {
  int degree = 3;
  std::vector<double> knots;         // clamped: first and last break repeated degree+1 times
  std::vector<double> coefficients;  // knots.size() − degree − 1

  static std::vector<double> clamped_knots(const std::vector<double>& breaks, int degree) {
    if (breaks.size() < 2) throw std::invalid_argument("B-spline: need at least two breaks");
    std::vector<double> t(static_cast<std::size_t>(degree), breaks.front());
    t.insert(t.end(), breaks.begin(), breaks.end());
    t.insert(t.end(), static_cast<std::size_t>(degree), breaks.back());
    return t;
  }
  std::size_t size() const { return coefficients.size(); }
  std::vector<double> breaks() const {
    return {knots.begin() + degree, knots.end() - degree};
  }
  // Knot span μ with t[μ] ≤ x < t[μ+1] (x clamped into the range; the last span is closed).
  std::size_t span(double x) const {
    const std::size_t n = knots.size() - static_cast<std::size_t>(degree) - 1;
    if (x >= knots[n]) return n - 1;
    if (x <= knots[static_cast<std::size_t>(degree)]) return static_cast<std::size_t>(degree);
    const auto it = std::upper_bound(knots.begin() + degree, knots.begin() + static_cast<std::ptrdiff_t>(n) + 1, x);
    return static_cast<std::size_t>(it - knots.begin()) - 1;
  }
  // The degree+1 non-zero cubic basis values at x (Cox–de Boor; NURBS Book A2.2): N[r] belongs
  // to coefficient μ − degree + r.
  std::array<double, 4> cubic_basis(double x, std::size_t mu) const {
    std::array<double, 4> N{1, 0, 0, 0}, left{}, right{};
    for (int j = 1; j <= 3; ++j) {
      left[static_cast<std::size_t>(j)] = x - knots[mu + 1 - static_cast<std::size_t>(j)];
      right[static_cast<std::size_t>(j)] = knots[mu + static_cast<std::size_t>(j)] - x;
      double saved = 0;
      for (int r = 0; r < j; ++r) {
        const double tmp = N[static_cast<std::size_t>(r)] /
                           (right[static_cast<std::size_t>(r + 1)] + left[static_cast<std::size_t>(j - r)]);
        N[static_cast<std::size_t>(r)] = saved + right[static_cast<std::size_t>(r + 1)] * tmp;
        saved = left[static_cast<std::size_t>(j - r)] * tmp;
      }
      N[static_cast<std::size_t>(j)] = saved;
    }
    return N;
  }
  // de Boor's algorithm (any degree ≤ 8); outside the breaks the end polynomial continues.
  double value(double x) const {
    const std::size_t mu = span(x);
    const auto p = static_cast<std::size_t>(degree);
    std::array<double, 9> d{};
    for (std::size_t j = 0; j <= p; ++j) d[j] = coefficients[j + mu - p];
    for (std::size_t r = 1; r <= p; ++r)
      for (std::size_t j = p; j >= r; --j) {
        const double a = (x - knots[j + mu - p]) / (knots[j + 1 + mu - r] - knots[j + mu - p]);
        d[j] = (1 - a) * d[j - 1] + a * d[j];
      }
    return d[p];
  }
  // The derivative as a B-spline of one degree less.
  BSpline derivative() const {
    if (degree < 1) throw std::invalid_argument("B-spline: derivative of a degree-0 spline");
    BSpline d;
    d.degree = degree - 1;
    d.knots.assign(knots.begin() + 1, knots.end() - 1);
    for (std::size_t i = 0; i + 1 < coefficients.size(); ++i) {
      const double dt = knots[i + static_cast<std::size_t>(degree) + 1] - knots[i + 1];
      d.coefficients.push_back(dt > 0 ? degree * (coefficients[i + 1] - coefficients[i]) / dt : 0.0);
    }
    return d;
  }
};

}  // namespace trajopt::fit
