#pragma once
// Scenario → the verification systems that are not ascents (falling_body, kepler).
#include "core/constants.hpp"
#include "ode/falling_body.hpp"
#include "ode/two_body.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

inline ode::FallingBodySystem falling_body_system(const scenario::Scenario& s) {
  ode::FallingBodyConfig c;
  const auto& f = s.propagation.falling_body;
  c.gravity_mps2 = f.g_mps2;
  c.initial_state = {0.0, 0.0, f.initial_height_m, 0.0, 0.0, f.initial_velocity_mps};
  c.end_time_s = s.propagation.end_time_s;
  return ode::FallingBodySystem(c);
}

inline ode::TwoBodyConfig two_body_config(const scenario::Scenario& s) {
  ode::TwoBodyConfig c;
  c.gravity.mu = s.body.mu_m3ps2;
  c.gravity.reference_radius_m = s.body.radius_m;
  c.gravity.use_j2 = s.body.j2 != 0.0;
  c.gravity.j2 = s.body.j2;
  const auto& k = s.propagation.kepler;
  const double rp = s.body.radius_m + k.periapsis_altitude_m;
  const double ra = s.body.radius_m + k.apoapsis_altitude_m;
  c.initial_elements.semi_major_axis_m = 0.5 * (rp + ra);
  c.initial_elements.eccentricity = (ra - rp) / (ra + rp);
  c.initial_elements.inclination_rad = k.inclination_deg * constants::deg;
  c.initial_elements.raan_rad = k.raan_deg * constants::deg;
  c.initial_elements.argument_of_periapsis_rad = k.arg_periapsis_deg * constants::deg;
  c.initial_elements.true_anomaly_rad = k.true_anomaly_deg * constants::deg;
  c.end_time_s = s.propagation.end_time_s;
  return c;
}

}  // namespace trajopt::mission
