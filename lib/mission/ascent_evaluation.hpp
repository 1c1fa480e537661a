#pragma once
// One evaluation of the parameterised MAV ascent (SPEC §6): parameters + insertion reserve →
// lift-off mass (GLOM), propagation to the coast apoapsis, impulsive insertion burn, and every
// quantity the optimisation problem constrains. Shared by `propagate` and the optimiser.
#include <string>
#include <vector>

#include "mission/propagation_run.hpp"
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

  double coast_apoapsis_radius_m = 0;   // radius at the insertion point (0: never reached)
  // r̂·v just before the insertion burn: 0 at a true apoapsis, < 0 when the vehicle was already
  // descending at the last burnout (the ODE then burns at burnout, ode/ascent.hpp).
  double insertion_radial_velocity_mps = 0;
  // Largest dynamic pressure over the recorded trajectory rows (record_trajectory only, else 0).
  double max_dynamic_pressure_pa = 0;
  double final_periapsis_altitude_m = 0, final_apoapsis_altitude_m = 0, final_inclination_deg = 0;
  double target_periapsis_radius_m = 0;  // a(1 − e) of the parameters
};

// reserve_kg < 0: find the reserve that exactly covers the insertion burn (fixed point on
// reserve = m_dry·(1 − E)/E, E = exp(−ΔV/(g0 Isp)), a few propagations).
AscentEvaluation evaluate_ascent(const scenario::Scenario& s, const std::vector<double>& params,
                                 double reserve_kg, bool record_trajectory);

// parameters.csv rows: the 14 seed parameters (scenario bounds, units, active flags) and the
// insertion reserve.
std::vector<output::ParameterRow> parameter_rows(const scenario::Scenario& s,
                                                 const std::vector<double>& params,
                                                 double reserve_kg);

inline constexpr const char* reserve_parameter_name = "insertion_reserve_kg";

}  // namespace trajopt::mission
