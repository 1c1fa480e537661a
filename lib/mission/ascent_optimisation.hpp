#pragma once
// One complete optimisation of a parameter-mode ascent (what `trajopt run` does, without the
// files): MBH (scenario.optimiser) around NLopt SLSQP or Ipopt on AscentProblem, then the best
// point re-propagated. Shared by `trajopt run` and `trajopt bench --mode run`.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_problem.hpp"
#include "optimise/mbh.hpp"
#include "optimise/problem.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct OptimisationControl {
  int threads = 0;                              // 0: all cores (capped at the chain count)
  const std::atomic<bool>* stop_flag = nullptr;  // SIGINT/SIGTERM in the app
  std::function<void(const optimise::MbhProgress&)> progress;  // one call per hop
  bool record_best_trajectory = true;           // re-propagate the best point with its rows
};

// MBH (scenario.optimiser) around the local solver on any problem, chain 0 starting from x0.
struct SearchResult {
  optimise::MbhResult mbh;
  std::vector<double> x;                        // best point (problem variables)
  std::string local_solver;                     // "slsqp" | "ipopt"
};
// Throws std::invalid_argument for unusable optimiser options.
SearchResult search(const optimise::Problem& p, std::vector<double> x0, const scenario::Scenario& s,
                    const OptimisationControl& control);

struct OptimisationResult {
  optimise::MbhResult mbh;
  std::vector<double> x;                        // best point (problem variables)
  AscentEvaluation best;                        // its propagation (rows if recorded)
  optimise::Evaluation best_evaluation;
  optimise::Assessment assessment;              // feasibility with optimiser.constraint_tolerance
  std::vector<ConstraintRecord> constraints;    // the best point's constraints one by one
  std::string local_solver;                     // "slsqp" | "ipopt"
  std::vector<output::ParameterRow> parameters;  // parameters.csv rows of the best point
};

// Throws std::invalid_argument for a scenario that is not a parameter-mode ascent or for
// unusable optimiser options; numerical trouble is survived and reported in the result.
OptimisationResult optimise_ascent(const scenario::Scenario& s, const OptimisationControl& control);


}  // namespace trajopt::mission
