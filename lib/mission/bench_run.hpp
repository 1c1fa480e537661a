#pragma once
// `trajopt bench --mode run`: complete optimisations (mission::optimise_ascent) timed per
// integrator setting. cpu_times.csv keeps its columns with these meanings in run mode
// (written to summary.csv too): cpu_s_* = process CPU time of one whole optimisation (all MBH
// threads); steps = propagations (problem evaluations) of the warm-up optimisation;
// rhs_evaluations = its local solves; position/velocity_error = distance between the final
// (post-insertion) state of its optimum and that of the reference optimisation; mass_error_kg =
// |GLOM − GLOM_reference|. The reference is the same optimisation with DOPRI8(7) at rtol 1e-13.
#include <string>
#include <vector>

#include "mission/bench.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::mission {

struct RunBenchReport {
  std::string reference;            // description of the reference optimisation
  bool reference_feasible = false;
  double reference_glom_kg = 0;
  std::vector<BenchRow> rows;       // ok = the optimisation ended feasible
  int failed = 0;                   // settings without a feasible optimum
  bool interrupted = false;         // BenchConfig::stop ended it: rows holds the completed settings
};

// Throws std::invalid_argument when the scenario is not a parameter-mode ascent.
RunBenchReport run_bench_optimisation(const scenario::Scenario& s, const std::vector<BenchSetting>& settings,
                                      const BenchConfig& config, int threads);

}  // namespace trajopt::mission
