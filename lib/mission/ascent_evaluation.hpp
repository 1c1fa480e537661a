#pragma once
// One evaluation of the parameterised MAV ascent (docs/formulation.md §3): parameters + insertion reserve →
// lift-off mass (GLOM), propagation to the coast apoapsis, impulsive insertion burn, and every
// quantity the optimisation problem constrains. Shared by `propagate` and the optimiser.
#include <atomic>
#include <string>
#include <vector>

#include "mission/propagation_run.hpp"
#include "ode/ascent_outcome.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct AscentEvaluation {
  PropagationReport propagation;
  bool propagated = false;          // the propagation succeeded (no numerical failure)
  bool reached_insertion = false;   // ended with the apoapsis insertion burn
  std::string failure;              // why not (impact, unreachable target, numerical, ...)

  double glom_kg = 0;               // payload + inert + loaded propellant (incl. reserve)
  std::vector<double> stage_propellant_kg;  // burned by each stage's burns
  double insertion_reserve_kg = 0;  // stage-2 propellant kept for the insertion burn
  double insertion_delta_v_mps = 0;
  double insertion_propellant_kg = 0;  // needed by the burn (rocket equation)
  // Needed but not on board (the burn then used all there was, for a smaller ΔV: ode/ascent.hpp).
  double insertion_shortfall_kg = 0;

  double coast_apoapsis_radius_m = 0;   // radius at the insertion point (0: never reached)
  // When the ascent did not insert, what the optimiser may still be told (AscentProblem):
  // predicted: the propagation ended (end time) on the final coast before its apoapsis, on a
  //   bound orbit; the apoapsis, the burn there and the inclination come from the two-body orbit
  //   of the final state;
  // unreachable: the target orbit cannot be reached from the (coast or predicted) apoapsis; the
  //   burn's ΔV and propellant are then a continuation beyond stopping the vehicle
  //   (ascent_evaluation.cpp), larger than any burn that can be done.
  // Both only say which way the target lies: reached_insertion stays false.
  bool predicted = false;
  bool unreachable = false;
  bool constraints_known() const { return reached_insertion || predicted || unreachable; }
  // r̂·v just before the insertion burn: 0 at a true apoapsis, < 0 when the vehicle was already
  // descending at the last burnout (the ODE then burns at burnout, ode/ascent.hpp).
  double insertion_radial_velocity_mps = 0;
  // How the propagation ended and the path extrema, filled during it (ode/ascent_outcome.hpp).
  ode::AscentOutcome outcome;
  // Path extrema located on the solution (docs/formulation.md §10), tracked when the target
  // limits one of them or trajectory rows are recorded (else 0): largest dynamic pressure,
  // largest sensed (non-gravitational) acceleration, lowest altitude from the end of the
  // vertical rise on (NaN when the ascent never leaves it).
  ode::PathExtremaValues path;
  double final_periapsis_altitude_m = 0, final_apoapsis_altitude_m = 0, final_inclination_deg = 0;
  double target_periapsis_radius_m = 0;  // a(1 − e) of the parameters
};

// reserve_kg < 0: find the reserve that exactly covers the insertion burn (fixed point on
// reserve = m_dry·(1 − E)/E, E = exp(−ΔV/(g0 Isp)), a few propagations).
// stop: polled before every integration step (a raised flag ends the propagation, status
// interrupted; the self-consistent reserve search then stops too).
AscentEvaluation evaluate_ascent(const scenario::Scenario& s, const std::vector<double>& params,
                                 double reserve_kg, bool record_trajectory, const std::atomic<bool>* stop = nullptr);

// The scenario's target limits a path extremum (target.max_dynamic_pressure_pa,
// max_acceleration_mps2 or min_altitude_m): the evaluation must track them.
bool has_path_limits(const scenario::Scenario& s);

// parameters.csv rows: the ascent parameters in seed order (scenario bounds, units, active flags)
// and the insertion reserve.
std::vector<output::ParameterRow> parameter_rows(const scenario::Scenario& s,
                                                 const std::vector<double>& params,
                                                 double reserve_kg);

inline constexpr const char* reserve_parameter_name = "insertion_reserve_kg";

}  // namespace trajopt::mission
