#pragma once
// Scenario kind `lowthrust` → ode::LowThrustConfig (docs/model.md §10.3). Degrees → radians; the thrust
// table rows become one natural cubic spline per velocity-frame component.
#include <array>
#include <vector>

#include "core/constants.hpp"
#include "models/lowthrust_thrust.hpp"
#include "ode/lowthrust.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

inline ode::LowThrustConfig lowthrust_config(const scenario::Scenario& s) {
  const auto& l = s.propagation.lowthrust;
  ode::LowThrustConfig c;
  c.mu = s.body.mu_m3ps2;
  c.body_radius_m = s.body.radius_m;
  c.gravity = l.gravity;
  c.initial_mass_kg = l.initial_mass_kg;
  c.isp_s = l.isp_s;
  c.constant_mass = l.constant_mass;
  switch (l.thrust_law) {
    case scenario::ThrustLaw::none: c.thrust = models::VfThrust(); break;
    case scenario::ThrustLaw::constant: c.thrust = models::VfThrust::constant(l.tangential_n, l.normal_n, l.binormal_n); break;
    case scenario::ThrustLaw::table: {
      std::vector<std::array<double, 4>> rows;
      for (const auto& r : l.thrust_table) rows.push_back({r.time_s, r.tangential_n, r.normal_n, r.binormal_n});
      c.thrust = models::VfThrust::table(rows);
      break;
    }
  }
  c.use_elements = l.from_orbit;
  c.initial_elements.semi_major_axis_m = l.semi_major_axis_m;
  c.initial_elements.eccentricity = l.eccentricity;
  c.initial_elements.inclination_rad = l.inclination_deg * constants::deg;
  c.initial_elements.raan_rad = l.raan_deg * constants::deg;
  c.initial_elements.argument_of_periapsis_rad = l.arg_periapsis_deg * constants::deg;
  c.initial_elements.true_anomaly_rad = l.true_anomaly_deg * constants::deg;
  c.initial_cartesian.r = {l.position_m[0], l.position_m[1], l.position_m[2]};
  c.initial_cartesian.v = {l.velocity_mps[0], l.velocity_mps[1], l.velocity_mps[2]};
  c.end_time_s = s.propagation.end_time_s;
  return c;
}

}  // namespace trajopt::mission
