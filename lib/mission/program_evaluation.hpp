#pragma once
// One evaluation of a program-mode ascent (docs/formulation.md "Program mode"): the design
// variables x written into a copy of the explicit scenario, its ODE configuration built and
// propagated to the end (stop_at cutoff: the last burn's cutoff), and the quantities the problem
// constrains and optimises: the lift-off and final mass and the Kepler elements of the final
// state in frame I.
#include <atomic>
#include <string>

#include "core/elements.hpp"
#include "mission/propagation_run.hpp"
#include "ode/ascent_outcome.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct ProgramEvaluation {
  PropagationReport propagation;
  bool configured = false;  // the scenario at x gave a consistent ODE configuration
  bool propagated = false;  // the propagation reached its end time (no failure, no impact)
  std::string failure;      // why not
  double glom_kg = 0;
  double final_mass_kg = 0;
  // Dropped before the end: stage inert masses at separation, element-group casings with any
  // propellant left in them. Propellant burned = glom − final − dropped.
  double dropped_kg = 0;
  double propellant_kg() const { return glom_kg - final_mass_kg - dropped_kg; }
  // What the lift-off mass leaves beside the stages (inert with their structural share, loaded
  // propellant) and the element groups: vehicle.payload_kg plus any unallocated mass; with
  // design.objective max_payload (payload_kg 0) the payload at this point (docs/formulation.md §8).
  double payload_kg = 0;
  double end_time_s = 0;    // the configured end (cutoff)
  ode::AscentOutcome outcome;  // filled during the propagation (ode/ascent_outcome.hpp)
  // Path extrema located on the solution (docs/formulation.md §10), when tracked: the target
  // limits one, or record.
  ode::PathExtremaValues path;
  bool bound = false;       // the final orbit is an ellipse (elements meaningful)
  elements::KeplerElements elements;
};

// The scenario with x applied (design variables in order; separations that follow the burns
// re-derived). Needs s.design.
scenario::Scenario program_scenario(const scenario::Scenario& s, const double* x);

// Never throws for a configuration the ODE rejects at x (e.g. overlapping burns): that is a
// failure with its reason. record: trajectory rows (and steps with output.steps) for the files.
ProgramEvaluation evaluate_program(const scenario::Scenario& s, const double* x, bool record,
                                   const std::atomic<bool>* stop = nullptr);

}  // namespace trajopt::mission
