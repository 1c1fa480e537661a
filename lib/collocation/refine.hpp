#pragma once
// Mesh refinement (docs/formulation.md §11): solve, estimate every interval's relative local
// error (hermite_simpson.hpp), split the intervals above the tolerance — into 2 to 4 pieces by
// how far above, as the local error falls like h⁴ — interpolate the solution onto the new mesh
// as the next start, and repeat until the largest error is below the tolerance and the objective
// changed by less than its tolerance since the previous mesh.
#include <string>
#include <vector>

#include "collocation/ipopt_adapter.hpp"
#include "collocation/problem.hpp"

namespace trajopt::collocation {

struct RefineSettings {
  double error_tolerance = 1e-7;     // relative local error of every interval
  double objective_tolerance = 0;    // objective change between meshes (objective units)
  int max_mesh_iterations = 10;
  int max_intervals_per_phase = 2000;
  IpoptSettings ipopt;
};

struct MeshIteration {
  int iteration = 0;
  int intervals = 0;                 // all phases
  std::vector<int> phase_intervals;  // per phase
  int variables = 0, constraints = 0, nonzeros = 0;
  double objective = 0;
  double objective_change = 0;       // to the previous mesh (0 on the first)
  double max_error = 0;              // largest relative local error after the solve
  int ipopt_iterations = 0;
  double cpu_s = 0;
  std::string status;
};

struct RefineResult {
  bool success = false;      // converged: errors and objective change within tolerance
  std::string message;       // why not
  Problem problem;           // on the last mesh
  Solution solution;         // the last solve's
  std::vector<MeshIteration> log;
};

// Relative local error of every interval of every phase (weights: the largest |x_i| in the phase).
std::vector<std::vector<double>> mesh_errors(const Problem& p, const Solution& s);

// s (on the meshes of `from`) at the collocation points of `to` (same phases and times): states
// by the Hermite cubic, controls by the quadratic of the interval that holds each point.
Solution resample(const Problem& from, const Solution& s, const Problem& to);

RefineResult refine(Problem problem, Solution guess, const RefineSettings& settings);

}  // namespace trajopt::collocation
