#pragma once
// Parallel elements of a vehicle: groups of identical engines with their own propellant (strap-on
// boosters) that burn alongside the stages. A group ignites at start_s, burns for duration_s (at
// most until it runs dry) and is jettisoned at its burnout: its casings and whatever propellant
// is left. Propellant integrals are exact for the linear pieces of a thrust table (propulsion.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "models/propulsion.hpp"

namespace trajopt::models {

struct ElementGroup {
  std::string name;
  int count = 1;              // identical elements burning together
  Stage element;              // one element: thrust/Isp (constant or table), inert mass
  double propellant_kg = 0;   // loaded per element
  double start_s = 0;         // ignition, time since lift-off
  double duration_s = 0;      // burnout (and jettison) at start_s + duration_s
  double end_s() const { return start_s + duration_s; }
};

// ∫₀^L T(s)/(g0 Isp(s)) ds for T = T0 + a·s and Isp = I0 + b·s, exactly:
// (a/b)·L + (T0 − a·I0/b)/b · ln(1 + bL/I0); for |bL/I0| < 0.1 the series
// (1/I0) Σ (−b/I0)^n [T0 L^(n+1)/(n+1) + a L^(n+2)/(n+2)], which has no cancellation as b → 0.
inline double linear_mass_flow_integral(double T0, double a, double I0, double b, double L) {
  const double x = b * L / I0;
  double m = 0.0;
  if (std::abs(x) < 0.1) {
    const double beta = -b / I0;
    double p = L, c = 1.0;  // p = L^(n+1), c = beta^n
    for (int n = 0; n < 24 && c != 0.0; ++n) {  // c = 0: the rest is 0 (and 0 · inf is not)
      m += c * (T0 * p / (n + 1) + a * p * L / (n + 2));
      p *= L;
      c *= beta;
    }
    m /= I0;
  } else {
    m = (a / b) * L + (T0 - a * I0 / b) / b * std::log1p(x);
  }
  return m / constants::g0;
}

// Propellant one element burns in its first tau seconds after ignition [kg].
inline double propellant_used_kg(const Stage& e, double tau) {
  if (!(tau > 0)) return 0.0;
  if (!e.has_table()) return mass_flow(e.thrust_n, e.isp_s) * tau;
  const auto& t = e.table.time_s;
  double m = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double u = std::max(t[k], 0.0), w = std::min(t[k + 1], tau);
    if (!(w > u)) continue;
    const int ki = static_cast<int>(k);
    const double T0 = stage_thrust(e, u, ki), I0 = stage_isp(e, u, ki), L = w - u;
    m += linear_mass_flow_integral(T0, (stage_thrust(e, w, ki) - T0) / L, I0, (stage_isp(e, w, ki) - I0) / L, L);
  }
  return m;
}

// Burn time after which one element has used propellant_kg (runs dry); +∞ if its thrust ends
// first (constant thrust 0, or a table that ends with propellant left).
inline double time_to_dry_s(const Stage& e, double propellant_kg) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (!(propellant_kg > 0)) return 0.0;
  if (!e.has_table()) {
    const double f = mass_flow(e.thrust_n, e.isp_s);
    return f > 0 ? propellant_kg / f : inf;
  }
  double lo = 0.0, hi = e.table.time_s.back();
  if (propellant_used_kg(e, hi) < propellant_kg) return inf;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (propellant_used_kg(e, mid) < propellant_kg ? lo : hi) = mid;
  }
  return hi;
}

// Mass dropped at the group's burnout: every element's inert mass and unburned propellant.
inline double jettison_mass_kg(const ElementGroup& g) {
  const double left = std::max(0.0, g.propellant_kg - propellant_used_kg(g.element, g.duration_s));
  return g.count * (g.element.inert_mass_kg + left);
}

inline void validate_group(const ElementGroup& g) {
  const std::string w = "element group '" + g.name + "'";
  if (g.count < 1) throw std::invalid_argument(w + ": count must be ≥ 1");
  if (!(g.propellant_kg >= 0)) throw std::invalid_argument(w + ": propellant must be ≥ 0");
  if (!(g.start_s >= 0) || !(g.duration_s >= 0)) throw std::invalid_argument(w + ": start and duration must be ≥ 0");
  validate_stage(g.element);
  // The burn uses only the propellant on board (round-off of a duration that ends at "dry").
  if (propellant_used_kg(g.element, g.duration_s) > g.propellant_kg * (1 + 1e-12) + 1e-12)
    throw std::invalid_argument(w + ": burns more propellant than it carries");
}

}  // namespace trajopt::models
