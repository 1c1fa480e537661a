#pragma once
// Scenario (validated plain structs) → AscentConfig (the ODE's plain configuration).
//
// Explicit mode (burns + guidance.phases in the scenario) maps one to one.
// Parameter mode (the ascent parameters of docs/formulation.md §1) builds the phase structure
// from a parameter vector (values in seed order, indexed by scenario::index(AscentParameter)):
//   vertical_rise  [0, t_v)              thrust along Up
//   control_1      [t_v, t_v + t_T1)     thrust at ε_T1 off the vertical, azimuth ψ_T1 from north,
//                                        thrust T_T1. During the rise V_G is vertical, so the
//                                        sources' gimbal angles relative to V_G (with χ_G := 0,
//                                        PT-W5 of docs/model.md §12) are exactly these local angles:
//                                        elevation = 90° − ε_T1, azimuth = ψ_T1.
//   gravity_turn   [t_v + t_T1, …)       thrust along V_G (stage 1, coast, stage 2)
//   control_2      [t_2s + t_T2, t_2s + t_2)  gimbal ε_T2 relative to V_G (ψ = 0), thrust T_T2,
//                                        where t_2s = t_1 + t_c1 is stage-2 ignition
//   coast          after stage-2 burnout, to apoapsis, then the impulsive insertion burn.
//   Stage 1 burns [0, t_1) and separates at t_1; stage 2 burns [t_1 + t_c1, t_1 + t_c1 + t_2).
//   Target orbit: periapsis radius a(1 − e), apoapsis radius a(1 + e) (a from the centre).
#include <string>
#include <vector>

#include "ode/ascent_config.hpp"
#include "ode/ascent_propellant.hpp"
#include "scenario/mass_budget.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

// Kind ascent, explicit mode. Throws std::invalid_argument for inconsistencies the scenario
// layer cannot see (the ODE validates the rest).
ode::AscentConfig ascent_config_explicit(const scenario::Scenario& s);

// Kind ascent, parameter mode; `values` holds the ascent parameters in seed order, and
// `initial_mass_kg` is the lift-off mass (the problem computes it from the loaded propellant).
ode::AscentConfig ascent_config_from_parameters(const scenario::Scenario& s,
                                                const std::vector<double>& values,
                                                double initial_mass_kg);

// The nominal parameter vector (each parameter's `value`), seed order.
std::vector<double> nominal_parameters(const scenario::Scenario& s);

// Mass at the insertion burn with no propellant left: payload + the last stage's inert mass
// (the earlier stages were dropped at staging). 0 without stages.
double dry_mass_at_insertion(const scenario::Scenario& s);

// Propellant burned by each stage over its burns [kg] (ode/ascent_propellant.hpp).
using ode::propellant_burned_kg;

// The lift-off mass budget of explicit mode for configuration c (its burns give the propellant of
// the stages without propellant_kg).
scenario::MassBudget explicit_mass_budget(const scenario::Scenario& s, const ode::AscentConfig& c);

// Loaded mass of every element group (count × (inert + propellant)) [kg].
double element_groups_mass_kg(const scenario::Vehicle& v);

// Model parts shared by both modes (body, atmosphere, aerodynamics, launch site).
void apply_environment(const scenario::Scenario& s, ode::AscentConfig& c);

}  // namespace trajopt::mission
