#pragma once
// Exact first derivatives of the parameterised ascent (docs/formulation.md §9): of the lift-off
// mass and of every quantity AscentProblem constrains, with respect to the active parameters
// and the insertion reserve.
//
//   * parameters → configuration (event times, a phase's own thrust and angles, lift-off and
//     inert masses, target orbit): this map is affine in every parameter, or bilinear (thrust ×
//     burn time in the loaded propellant, a(1 − e)): affine in each parameter alone, so a one-sided
//     difference of the map itself is its derivative up to rounding (~1e-11 relative) wherever
//     it keeps its structure (the phases, burns and separations it builds);
//   * the propagation: the recorded step and event sequence replayed with the state, the time
//     and those configuration values as dual numbers (integrators/sensitivity.hpp), the model
//     written once (ode/ascent.hpp rhs with AscentPhaseValues);
//   * the insertion burn, coast apoapsis and inclination: closed forms in dual arithmetic.
// Available for the Runge–Kutta integrators; sensitivities_unavailable() says why not otherwise.
#include <string>
#include <vector>

#include "integrators/sensitivity.hpp"
#include "mission/ascent_evaluation.hpp"
#include "ode/ascent.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

// The system one evaluation propagates: the configuration from the parameters with the lift-off
// mass from the loaded propellant (ev receives glom_kg, stage_propellant_kg, the reserve and the
// target periapsis radius). May throw std::invalid_argument (an inconsistent configuration).
ode::AscentSystem ascent_system(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                AscentEvaluation& ev);

// evaluate_ascent for one reserve ≥ 0 with every step and event of the propagation also
// recorded in `trace` (the same propagation: the trace only observes).
AscentEvaluation evaluate_ascent_traced(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                        bool record_trajectory, integrators::Trace<ode::AscentSystem>& trace);

// Why exact derivatives are not available for this scenario ("" when they are): TSI, element
// groups, thrust tables, a dynamic-pressure limit, angle programmes that are not constant.
std::string sensitivities_unavailable(const scenario::Scenario& s);

// Derivatives along the variables: the parameters `active` followed by the
// insertion reserve. Each vector has one entry per variable.
struct AscentSensitivities {
  bool ok = false;
  std::string reason;  // why not (the caller then uses finite differences)
  std::vector<double> glom_kg, coast_apoapsis_radius_m, target_periapsis_radius_m, insertion_propellant_kg,
      inclination_deg, insertion_radial_velocity_mps;
};

// At the point (params, reserve) whose evaluation `ev` and propagation `trace` are given (from
// evaluate_ascent_traced with the same arguments). Only an ascent that reached its insertion has
// derivatives here.
AscentSensitivities ascent_sensitivities(const scenario::Scenario& s, const std::vector<double>& params, double reserve_kg,
                                         const std::vector<scenario::AscentParameter>& active, const AscentEvaluation& ev,
                                         const integrators::Trace<ode::AscentSystem>& trace);

}  // namespace trajopt::mission
