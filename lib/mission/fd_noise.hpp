#pragma once
// The factor by which a problem inflates its variables' scale for finite-difference steps
// (gradients.hpp: h = sqrt(ε)·max(|x|, scale) forward, cbrt(ε)·… central), so that the step
// balances truncation error against the propagation's own noise ε_A instead of machine ε
// (Gill, Murray & Wright, Practical Optimization §8.6): sqrt(ε_A/ε) forward, cbrt(ε_A/ε)
// central, at least 1. ε_A is the relative tolerance of the adaptive methods; RK4 has a fixed
// step sequence, so its result is smooth in the parameters up to the event root finding (1e-12).
#include <algorithm>
#include <cmath>
#include <limits>

#include "scenario/scenario.hpp"

namespace trajopt::mission {

inline double fd_noise_factor(const scenario::Integrator& in, scenario::Gradient g) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double acc = in.method == scenario::Method::rk4 ? 1e-12 : std::max(in.rtol, 4.0 * eps);
  return std::max(g == scenario::Gradient::central ? std::cbrt(acc / eps) : std::sqrt(acc / eps), 1.0);
}

}  // namespace trajopt::mission
