#pragma once
// Running extrema of scalar functions f(t, x(t)) along the solution (docs/formulation.md §10):
// the dynamic pressure, the sensed acceleration, the altitude. Each f and its rate ḟ are
// evaluated at every accepted point of the propagation (step starts and the states just before
// and after every event), never at output samples, so the extrema do not depend on
// output.sample_step_s. Between two consecutive accepted points of one mode the solution is
// smooth; where the cubic Hermite polynomial through (f, ḟ) at both ends has a stationary point
// inside that could replace the running extremum, the interval is flown again from its start with `refine_steps` classical RK4 steps of
// the same right-hand side, f and ḟ are evaluated at each, and the extremum is located on the
// Hermite cubics of those short sub-intervals. Kinks (ḟ jumps at staging or thrust changes) are
// always interval ends, where f itself is exact.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/rk4.hpp"

namespace trajopt::ode {

// One extremum so far: its value and when it happened (NaN while nothing is known).
struct Extremum {
  double value = std::numeric_limits<double>::quiet_NaN();
  double t_s = std::numeric_limits<double>::quiet_NaN();
  bool known() const { return !std::isnan(value); }
};

// The value and rate of f at one point.
struct PathSample {
  double f = 0, rate = 0;
};

// The running maximum (sign = +1) or minimum (sign = −1) of one f.
class RunningExtremum {
 public:
  explicit RunningExtremum(double sign = 1.0) : sign_(sign) {}
  double sign() const { return sign_; }
  void offer(double t, double f) {
    if (std::isfinite(f) && (!best_.known() || sign_ * f > sign_ * best_.value)) best_ = {f, t};
  }
  const Extremum& extremum() const { return best_; }
  // Whether a value within `slack` of v could still replace the extremum so far.
  bool could_improve(double v, double slack) const {
    return !best_.known() || sign_ * v + slack > sign_ * best_.value;
  }

 private:
  double sign_;
  Extremum best_;
};

// Stationary points in (0, 1) of the cubic Hermite c0 + c1 s + c2 s² + c3 s³ through f0 with
// slope d0 at s = 0 and f1 with slope d1 at s = 1 (slopes per unit s): how many (≤ 2), in s.
inline int hermite_stationary(double f0, double d0, double f1, double d1, std::array<double, 2>& s) {
  const double c2 = 3 * (f1 - f0) - 2 * d0 - d1, c3 = 2 * (f0 - f1) + d0 + d1;
  const double A = 3 * c3, B = 2 * c2, C = d0;  // p'(s) = C + B s + A s²
  int n = 0;
  auto keep = [&](double r) {
    if (r > 0.0 && r < 1.0 && n < 2) s[static_cast<std::size_t>(n++)] = r;
  };
  const double scale = std::abs(A) + std::abs(B) + std::abs(C);
  if (!(scale > 0)) return 0;
  if (std::abs(A) <= 1e-14 * scale) {
    if (B != 0.0) keep(-C / B);
    return n;
  }
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return 0;
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));  // stable roots q/A and C/q
  keep(q / A);
  if (q != 0.0) keep(C / q);
  return n;
}
inline double hermite_value(double f0, double d0, double f1, double d1, double s) {
  const double c2 = 3 * (f1 - f0) - 2 * d0 - d1, c3 = 2 * (f0 - f1) + d0 + d1;
  return f0 + s * (d0 + s * (c2 + s * c3));
}

// The interior stationary points of the Hermite cubic of f over [t0, t1], offered to `e`;
// true when there was one. Non-finite rates: nothing (the end values are offered separately).
inline bool offer_hermite_interior(double t0, const PathSample& p0, double t1, const PathSample& p1, RunningExtremum* e) {
  const double h = t1 - t0;
  if (!(h > 0) || !std::isfinite(p0.rate) || !std::isfinite(p1.rate) || !std::isfinite(p0.f) || !std::isfinite(p1.f))
    return false;
  const double d0 = h * p0.rate, d1 = h * p1.rate;
  std::array<double, 2> s{};
  const int n = hermite_stationary(p0.f, d0, p1.f, d1, s);
  if (e)
    for (int k = 0; k < n; ++k) e->offer(t0 + s[static_cast<std::size_t>(k)] * h, hermite_value(p0.f, d0, p1.f, d1, s[static_cast<std::size_t>(k)]));
  return n > 0;
}

inline constexpr int refine_steps = 64;

// K path functions over the smooth interval [t0, t1] from the state x0: when the Hermite cubic
// of any of them has an interior stationary point, re-fly the interval with refine_steps RK4
// steps of rhs(t, x, dx) and offer the interior extrema of every sub-interval to `track[k]`
// (null: not tracked). sample(t, x) → std::array<PathSample, K>; p0, p1 the samples at the ends.
template <int N, int K, class Rhs, class Sample>
void locate_interior_extrema(double t0, const std::array<double, N>& x0, const std::array<PathSample, K>& p0, double t1,
                             const std::array<PathSample, K>& p1, const std::array<RunningExtremum*, K>& track,
                             const Rhs& rhs, const Sample& sample) {
  // Re-fly only where the cubic's interior extremum, allowed to be off by once more its bump
  // beyond the end values, could replace the extremum so far: a bump far below the running
  // maximum (q wiggling near 0 on a coast) costs nothing.
  bool any = false;
  for (int k = 0; k < K && !any; ++k) {
    if (!track[k]) continue;
    RunningExtremum local(track[k]->sign());
    if (!offer_hermite_interior(t0, p0[k], t1, p1[k], &local)) continue;
    const double v = local.extremum().value;
    const double end = track[k]->sign() > 0 ? std::max(p0[k].f, p1[k].f) : std::min(p0[k].f, p1[k].f);
    any = track[k]->could_improve(v, std::abs(v - end) + 1e-12 * std::abs(v));
  }
  if (!any) return;
  const double h = (t1 - t0) / refine_steps;
  std::array<double, N> x = x0, k1{}, k2{}, k3{}, k4{}, xs{};
  std::array<PathSample, K> prev = p0;
  double t = t0;
  for (int j = 0; j < refine_steps; ++j) {
    rhs(t, x.data(), k1.data());
    core::classical_rk4_step(rhs, t, x, h, k1, k2, k3, k4, xs, x);
    const double tn = j + 1 == refine_steps ? t1 : t0 + (j + 1) * h;
    const std::array<PathSample, K> cur = sample(tn, x.data());
    for (int k = 0; k < K; ++k) {
      if (!track[k]) continue;
      offer_hermite_interior(t, prev[k], tn, cur[k], track[k]);
      if (j + 1 < refine_steps) track[k]->offer(tn, cur[k].f);  // the last one is the accepted end
    }
    prev = cur;
    t = tn;
  }
}

}  // namespace trajopt::ode
