#pragma once
// A multiphase optimal-control problem for direct collocation (docs/formulation.md §11).
//
// Phase p runs from boundary time t_p to t_{p+1} (times fixed or free within bounds), with its
// own dynamics and mesh; every phase has the same state and control dimensions. Linkage: the
// first state of phase p + 1 equals the last state of phase p plus a constant jump (staging,
// jettison); controls may jump at a phase boundary. The initial state is fixed. Final
// constraints are functions of the last state of the last phase; the objective is linear in it.
#include <memory>
#include <string>
#include <vector>

#include "collocation/dynamics.hpp"
#include "collocation/mesh.hpp"

namespace trajopt::collocation {

struct BoundaryTime {
  double value = 0;  // fixed value, or the start value when free
  bool free = false;
  double lower = 0, upper = 0;  // when free
};

// c(t, x, u) with bounds lower ≤ c ≤ upper at every collocation point of a phase (a path
// constraint). Rows should be O(1).
class PointConstraints {
 public:
  virtual ~PointConstraints() = default;
  virtual int size() const = 0;
  virtual double lower(int row) const = 0;
  virtual double upper(int row) const = 0;
  // c (size() values) and, when jac is not null, ∂c/∂(x, u, t) row-major: size() rows of
  // states + controls + 1 columns (as PhaseDynamics::evaluate).
  virtual void evaluate(double t, const double* x, const double* u, double* c, double* jac) const = 0;
};

struct Phase {
  std::string name;
  std::shared_ptr<const PhaseDynamics> dynamics;
  Mesh mesh;
  std::vector<double> state_lower, state_upper;      // per state component (±inf allowed)
  std::vector<double> control_lower, control_upper;  // per control component
  bool controls_fixed = false;  // controls without effect (a coast): held at the guess
  std::vector<bool> controls_held;  // per control component (empty: none): held at the guess
  std::shared_ptr<const PointConstraints> path;  // at every collocation point (may be null)
};

// g(x_f) with bounds lower ≤ g ≤ upper; rows should be O(1).
class FinalConstraints {
 public:
  virtual ~FinalConstraints() = default;
  virtual int size() const = 0;
  virtual double lower(int row) const = 0;
  virtual double upper(int row) const = 0;
  // g (size() values) and, when jac is not null, ∂g/∂x_f row-major (size() × states).
  virtual void evaluate(const double* x_final, double* g, double* jac) const = 0;
};

struct Problem {
  int states = 0, controls = 0;
  std::vector<BoundaryTime> times;             // phases.size() + 1
  std::vector<Phase> phases;
  std::vector<std::vector<double>> jumps;      // phases.size() − 1 vectors of `states`
  std::vector<double> initial_state;           // fixed
  std::shared_ptr<const FinalConstraints> final_constraints;  // may be null
  std::vector<double> objective_weights;       // minimise Σ w_i x_f,i + w_t t_f
  double objective_time_weight = 0;
  // Variable scales: NLP variables are value / scale, defect rows are divided by the state's.
  std::vector<double> state_scale, control_scale;
  double time_scale = 1.0;

  void validate() const;
};

// States and controls of every phase at its collocation points (point-major: x[j·n + i]),
// with the boundary times: a guess, or a solution.
struct PhaseSolution {
  std::vector<double> x, u;
};
struct Solution {
  std::vector<double> times;
  std::vector<PhaseSolution> phases;
};

}  // namespace trajopt::collocation
