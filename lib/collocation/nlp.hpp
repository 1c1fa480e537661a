#pragma once
// The collocation problem as a sparse NLP (docs/formulation.md §11). Variables, scaled to O(1)
// by the problem's scales: for each phase and collocation point the states then the controls,
// then the free boundary times. Constraint rows, in this order:
//   per phase, per interval: n Hermite and n Simpson defects (divided by the state scales);
//   per phase boundary: n linkage rows x_{p+1}(0) − x_p(end) − jump = 0;
//   per phase with a free boundary time: its duration ≥ 0 (divided by the time scale);
//   the final constraints;
//   per phase with path constraints, per collocation point: its rows.
// The Jacobian's sparsity pattern (a dense block per interval over its three points and the
// phase's free times) is computed once, in the constructor.
#include <vector>

#include "collocation/hermite_simpson.hpp"
#include "collocation/problem.hpp"

namespace trajopt::collocation {

class Nlp {
 public:
  // The guess gives the start point and the values of controls held fixed.
  Nlp(const Problem& problem, const Solution& guess);

  int variables() const { return n_var_; }
  int constraints() const { return n_con_; }
  int nonzeros() const { return static_cast<int>(jac_rows_.size()); }
  const std::vector<double>& start() const { return start_; }
  const std::vector<int>& jacobian_rows() const { return jac_rows_; }
  const std::vector<int>& jacobian_cols() const { return jac_cols_; }

  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  double objective(const double* z) const;
  void objective_gradient(const double* z, double* grad) const;
  void constraint_values(const double* z, double* g) const;
  void jacobian_values(const double* z, double* values) const;

  Solution solution(const double* z) const;  // unscaled
  std::vector<double> scaled(const Solution& s) const;

 private:
  int point_index(int phase, int point) const { return var_offset_[phase] + point * (n_ + nu_); }
  double time_value(const double* z, int boundary) const;
  // The path rows of every phase (values, and the Jacobian entries in pattern order when jac).
  void path_values(const double* z, double* g, double* jac) const;
  void evaluate_phase_points(const double* z, int phase, bool with_jacobian, std::vector<PointEvaluation>& out,
                             std::vector<double>& x, std::vector<double>& u) const;

  const Problem& p_;
  int n_ = 0, nu_ = 0, n_var_ = 0, n_con_ = 0;
  std::vector<int> var_offset_;    // per phase
  std::vector<int> time_var_;      // per boundary time: variable index or −1
  std::vector<int> duration_rows_; // per phase: row index of its duration ≥ 0, or −1
  int link_row0_ = 0, final_row0_ = 0, path_row0_ = 0;
  std::vector<double> var_scale_, start_;
  std::vector<int> jac_rows_, jac_cols_;
};

}  // namespace trajopt::collocation
