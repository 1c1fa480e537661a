#pragma once
// Propellant of the ascent's burns, exactly as the ODE burns it (ode/ascent.hpp add_thrust):
// ṁ = T/(g0 Isp) with T = a guidance phase's own thrust where it sets one (absolute), else
// throttle × the stage's (constant, or its table, linear between rows and 0 outside them), and
// Isp the stage's (constant, or the table's column). Both are linear between consecutive phase
// starts and table rows, and ṁ depends on time only, so every piece integrates in closed form.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/constants.hpp"
#include "models/propulsion.hpp"
#include "models/vehicle.hpp"
#include "ode/ascent_config.hpp"

namespace trajopt::ode {


// Propellant [kg] burned by burn `b` of `c` from its ignition until `until_s` (clamped to the burn).
inline double burn_propellant_kg(const AscentConfig& c, const models::Burn& b, double until_s) {
  const auto& st = c.stages[static_cast<std::size_t>(b.stage)];
  const double t0 = b.start_s, t1 = std::min(until_s, b.start_s + b.duration_s);
  if (!(t1 > t0)) return 0.0;
  std::vector<double> cuts{t0, t1};
  for (const auto& ph : c.phases)
    if (ph.start_s > t0 && ph.start_s < t1) cuts.push_back(ph.start_s);
  for (double tk : st.table.time_s)
    if (t0 + tk > t0 && t0 + tk < t1) cuts.push_back(t0 + tk);
  std::sort(cuts.begin(), cuts.end());
  double used = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double u = cuts[i], w = cuts[i + 1], L = w - u;
    if (!(L > 0)) continue;
    const double mid = 0.5 * (u + w);
    std::size_t p = 0;
    while (p + 1 < c.phases.size() && c.phases[p + 1].start_s <= mid) ++p;
    const int k = models::thrust_interval_at(st, mid - t0);
    auto thrust = [&](double t) {
      const auto& ph = c.phases[p];
      return ph.thrust_n ? *ph.thrust_n : b.throttle * models::stage_thrust(st, t - t0, k);
    };
    auto isp = [&](double t) { return models::stage_isp(st, t - t0, k); };
    const double T0 = thrust(u), I0 = isp(u);
    used += models::linear_mass_flow_integral(T0, (thrust(w) - T0) / L, I0, (isp(w) - I0) / L, L);
  }
  return used;
}

// Propellant burned by each stage over all its burns [kg].
inline std::vector<double> propellant_burned_kg(const AscentConfig& c) {
  std::vector<double> out(c.stages.size(), 0.0);
  for (const auto& b : c.burns) out[static_cast<std::size_t>(b.stage)] += burn_propellant_kg(c, b, b.start_s + b.duration_s);
  return out;
}

// The first instant at which burn `b` has burned `available_kg` (bisection on the exact,
// non-decreasing integral, to the last representable time); the burn's end if it never does.
inline double burn_exhaustion_s(const AscentConfig& c, const models::Burn& b, double available_kg) {
  double lo = b.start_s, hi = b.start_s + b.duration_s;
  if (burn_propellant_kg(c, b, hi) < available_kg) return hi;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    (burn_propellant_kg(c, b, mid) < available_kg ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace trajopt::ode
