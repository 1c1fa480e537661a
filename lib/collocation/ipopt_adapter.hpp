#pragma once
// Solves a collocation Nlp with Ipopt's sparse interface: triplet Jacobian from the pattern
// computed once, the linear solver MUMPS, a limited-memory (L-BFGS) Hessian
// (docs/formulation.md §11).
#include <string>
#include <vector>

#include "collocation/nlp.hpp"

namespace trajopt::collocation {

struct IpoptSettings {
  double tolerance = 1e-9;            // Ipopt tol (scaled NLP)
  double constraint_tolerance = 1e-9;  // constr_viol_tol (scaled rows)
  int max_iterations = 3000;
  int print_level = 0;
  std::string linear_solver = "mumps";
  std::string hessian = "limited-memory";
  bool check_derivatives = false;      // Ipopt's derivative_test first-order (to stdout)
};

struct IpoptReport {
  bool success = false;   // solved (to tol or acceptable level)
  std::string status;     // Ipopt's return status
  int iterations = 0;
  double cpu_s = 0;
  double objective = 0;
  std::vector<double> z;  // the final point (scaled variables)
};

// Never throws for a solver failure: success false with the status.
IpoptReport solve_with_ipopt(const Nlp& nlp, const std::vector<double>& z0, const IpoptSettings& settings);

}  // namespace trajopt::collocation
