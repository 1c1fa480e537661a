#pragma once
// `run` with optimiser.refine: collocation (docs/formulation.md §11): the refinement of the best
// program-mode point, its result files and summary keys, and its derivative check.
#include <functional>
#include <vector>

#include "output/atomic_file.hpp"
#include "output/csv.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::app {

struct RefineOutcome {
  output::FileSet files;  // refined_trajectory.csv, refined_controls.csv, refine_log.csv (when solved)
  std::function<void(output::KeyValueTable&)> add_summary;  // refine_* and refined_* keys
  bool converged = false;  // mesh refinement converged and the re-propagation verified
};

// Never throws: a scenario the refinement cannot handle or a solver failure is reported on
// stderr and in summary.csv (refine_status failed / not_converged, refine_message); the
// search's result is written as always. parametrised_final_mass_kg: the best point's, for the gain.
RefineOutcome refine_best_point(const scenario::Scenario& s, const std::vector<double>& x,
                                double parametrised_final_mass_kg, bool quiet, const char* command = "run");

// --check-gradients with optimiser.refine: collocation: the collocation NLP's exact Jacobian at
// the initial guess (the design variables' values propagated) against central differences.
// Exit 0 when checked and within 1e-6, 1 otherwise.
int check_collocation_derivatives(const scenario::Scenario& s);

}  // namespace trajopt::app
