#pragma once
// How a local solve ended (optimise/local_solver.hpp).

namespace trajopt::optimise {

enum class LocalStatus {
  success,            // the library converged and our re-check finds the point feasible
  infeasible,         // the library converged, our re-check finds it infeasible
  iteration_limit,    // max_iterations reached
  evaluation_limit,   // max_evaluations / the caller's budget reached
  time_limit,         // the caller's deadline passed
  interrupted,        // the stop flag was raised
  roundoff_limited,   // NLopt: no further progress possible in floating point
  evaluation_failed,  // the final point's evaluation failed
  failure,            // any other library failure (message says which)
};

inline const char* to_string(LocalStatus s) {
  switch (s) {
    case LocalStatus::success: return "success";
    case LocalStatus::infeasible: return "infeasible";
    case LocalStatus::iteration_limit: return "iteration_limit";
    case LocalStatus::evaluation_limit: return "evaluation_limit";
    case LocalStatus::time_limit: return "time_limit";
    case LocalStatus::interrupted: return "interrupted";
    case LocalStatus::roundoff_limited: return "roundoff_limited";
    case LocalStatus::evaluation_failed: return "evaluation_failed";
    case LocalStatus::failure: return "failure";
  }
  return "unknown";
}

}  // namespace trajopt::optimise
