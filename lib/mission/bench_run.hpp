#pragma once
// `trajopt bench --mode run`: complete optimisations (mission::optimise_ascent in parameter
// mode, mission::optimise_program in program mode) timed per integrator setting. cpu_times.csv
// keeps its columns with these meanings in run mode (written to summary.csv too): cpu_s_* =
// process CPU time of one whole optimisation (all MBH threads); steps = propagations (problem
// evaluations) of the warm-up optimisation; rhs_evaluations = its local solves;
// position/velocity_error = distance between the final state of its optimum (post-insertion in
// parameter mode) and that of the reference optimisation; mass_error_kg = |objective − reference
// objective| in kg (the GLOM in parameter mode, the design's objective in program mode, e.g. the
// final mass). The reference is the same optimisation with DOPRI8(7) at rtol 1e-13.
#include <string>
#include <vector>

#include "mission/bench.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct RunBenchReport {
  std::string reference;            // description of the reference optimisation
  bool reference_feasible = false;
  std::string objective = "GLOM";   // what objective_kg is
  double reference_objective_kg = 0;
  std::vector<BenchRow> rows;       // ok = the optimisation ended feasible
  int failed = 0;                   // settings without a feasible optimum
  bool interrupted = false;         // BenchConfig::stop ended it: rows holds the completed settings
};

// Throws std::invalid_argument when the scenario is not an ascent in parameter or program mode.
RunBenchReport run_bench_optimisation(const scenario::Scenario& s, const std::vector<BenchSetting>& settings,
                                      const BenchConfig& config, int threads);

}  // namespace trajopt::mission
