#pragma once
// Plain configuration of the MAV ascent ODE (docs/model.md). The scenario layer maps the
// validated scenario onto this struct; AscentSystem checks consistency and throws
// std::invalid_argument with a message naming the offending field.
//
// Units: SI, angles in degrees where the field name says `_deg`, times in seconds since
// lift-off (t = 0 on the pad; frame I coincides with the Mars-fixed frame at t = 0).
#include <limits>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "models/aerodynamics.hpp"
#include "models/atmosphere.hpp"
#include "models/gravity.hpp"
#include "models/guidance.hpp"
#include "models/propulsion.hpp"
#include "models/vehicle.hpp"

namespace trajopt::ode {

struct BodyConfig {
  models::GravityModel gravity;                             // μ, R (J2 reference), optional J2
  double reference_radius_m = constants::mars::reference_radius;  // altitude h = |r| − R (MOLA sphere)
  double rotation_rate_radps = constants::mars::rotation_rate;    // Ω about +z
};

struct LaunchSite {
  double latitude_deg = 21.0;   // Nili Fossae (docs/model.md §9)
  double longitude_deg = 74.5;  // east positive, Mars-fixed
  double altitude_m = -600.0;   // MOLA
};

// Impulsive insertion burn at the apoapsis of the final coast (docs/model.md §6, corrected eqs.
// 6.11/6.14): ΔV = sqrt(μ (2/r_a − 1/a_target)) − V_a along the velocity, mass from the rocket
// equation with the Isp of `stage`. The propagation ends just after the burn.
struct InsertionBurn {
  bool enabled = false;
  double target_periapsis_altitude_m = 460e3;
  double target_apoapsis_altitude_m = 580e3;
  int stage = -1;  // Isp source; −1 = the last stage
  // Mass with no propellant left (payload + the last stage's inert mass): the burn cannot go
  // below it (InsertionResult::shortfall_kg). 0: no limit.
  double dry_mass_kg = 0;
  // a_target = R + (h_p + h_a)/2.
  double target_semi_major_axis_m(double reference_radius_m) const {
    return reference_radius_m + 0.5 * (target_periapsis_altitude_m + target_apoapsis_altitude_m);
  }
};

struct EndConditions {
  double end_time_s = std::numeric_limits<double>::infinity();  // terminal time event
  bool stop_at_apoapsis = false;  // terminate at the first apoapsis after the last burnout
  bool stop_at_impact = true;     // terminate when the altitude falls below pad − impact_margin_m
  double impact_margin_m = 1.0;   // keeps the impact surface off the pad itself (g(0) > 0)
};

struct AscentConfig {
  std::string name;
  BodyConfig body;
  models::AtmosphereConfig atmosphere;     // default: mars_gram_2005_fit
  models::AerodynamicsConfig aerodynamics;  // default: seed C_D(M), S = 0.091 m²
  bool drag_enabled = true;
  // Drag is switched on at this time (a time event). 0 = from lift-off. The Taylor integrator
  // may want a tiny positive value: |V_G| = sqrt(V_G·V_G) has no Taylor series at V_G = 0.
  double drag_start_s = 0.0;
  std::vector<models::Stage> stages;
  std::vector<models::Burn> burns;              // must not overlap; start-sorted not required
  std::vector<models::Separation> separations;  // drop stage inert mass at a time
  // Parallel element groups (strap-on boosters), burning alongside the burns above; each is
  // jettisoned at its burnout (at most AscentSystem::max_element_groups).
  std::vector<models::ElementGroup> element_groups;
  std::vector<models::GuidancePhase> phases;    // first must start at 0; start-sorted strictly
  LaunchSite launch;
  double initial_mass_kg = 0;  // GLOM
  EndConditions end;
  InsertionBurn insertion;
};

}  // namespace trajopt::ode
