#pragma once
// One row of the basin-hopping log (optimise/mbh.hpp writes it, output::mbh_log_table() prints it).
#include <cstddef>
#include <string>

#include "optimise/local_status.hpp"

namespace trajopt::optimise {

// One row per local solve (the mbh_log.csv columns, plus funnel/accepted/status).
struct MbhLogRow {
  std::size_t hop = 0;          // per chain, from 1
  unsigned chain = 0;
  std::size_t funnel = 0;       // per chain, from 1
  double start_objective = 0;   // at the local solve's starting point
  double local_objective = 0;
  double constraint_violation = 0;
  bool feasible = false;
  bool accepted = false;        // became the funnel's current point
  bool improved = false;        // significantly improved the chain's best
  double best_objective = 0;    // the chain's best after this hop
  bool best_feasible = false;
  std::size_t local_evaluations = 0;
  double wall_s = 0;            // since the start of evolve()
  LocalStatus local_status = LocalStatus::failure;
  std::string message;          // the local solver's message (failures are logged, survived)
};

}  // namespace trajopt::optimise
