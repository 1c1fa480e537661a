#pragma once
// One complete optimisation of a program-mode ascent (what `trajopt run` does with a design
// section, without the files): MBH around the local solver on ProgramProblem, then the best point
// re-propagated.
#include <string>
#include <vector>

#include "mission/ascent_optimisation.hpp"
#include "mission/program_problem.hpp"

namespace trajopt::mission {

struct ProgramOptimisationResult {
  SearchResult search;
  ProgramEvaluation best;  // the best point's propagation (rows if recorded)
  optimise::Evaluation best_evaluation;
  optimise::Assessment assessment;
  std::vector<ConstraintRecord> constraints;
  std::vector<output::ParameterRow> parameters;
};

// Throws std::invalid_argument for a scenario that is not in program mode or unusable options.
ProgramOptimisationResult optimise_program(const scenario::Scenario& s, const OptimisationControl& control);

}  // namespace trajopt::mission
