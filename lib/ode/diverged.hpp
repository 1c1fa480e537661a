#pragma once
// States no real trajectory reaches: a propagation that arrives at one has diverged numerically
// (e.g. a step far beyond the radius of convergence of its expansion), and the driver reports a
// numerical failure instead of carrying on with finite nonsense. Systems call these from their
// optional `diverged(t, x)` member (integrators/propagate.hpp).
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "core/constants.hpp"

namespace trajopt::ode {

// Why the velocity (vx, vy, vz) [m/s] cannot be a trajectory's, or "" when it can.
inline std::string speed_beyond_light(double vx, double vy, double vz) {
  const double v2 = vx * vx + vy * vy + vz * vz;
  if (v2 < constants::speed_of_light * constants::speed_of_light) return {};
  return fmt::format("speed {:.6g} m/s is not below the speed of light", std::sqrt(v2));
}

}  // namespace trajopt::ode
