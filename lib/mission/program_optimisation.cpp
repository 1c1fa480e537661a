#include "mission/program_optimisation.hpp"

namespace trajopt::mission {

ProgramOptimisationResult optimise_program(const scenario::Scenario& s, const OptimisationControl& control) {
  const ProgramProblem problem(s);
  ProgramOptimisationResult r;
  r.search = search(problem, problem.nominal_point(), s, control);
  const double* x = r.search.x.data();
  r.best = problem.program(x, control.record_best_trajectory);
  r.best_evaluation = problem.evaluation_of(r.best);
  r.assessment = optimise::assess(r.best_evaluation, s.optimiser.constraint_tolerance);
  r.constraints = problem.constraint_records(r.best);
  r.parameters = problem.parameter_rows(x);
  return r;
}

}  // namespace trajopt::mission
