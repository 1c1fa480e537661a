#pragma once
// NLopt's SLSQP (Kraft 1988; NLOPT_LD_SLSQP) behind the LocalSolver interface: the default
// local solver of MBH. Gradients come from compute_gradient() (analytic or finite
// differences); variables are scaled to [0, 1] from their bounds.
#include "optimise/local_solver.hpp"

namespace trajopt::optimise {

class NloptSlsqp final : public LocalSolver {
 public:
  explicit NloptSlsqp(LocalOptions options = {}) : options_(options) {}
  LocalResult solve(const Problem& problem, std::vector<double> x0,
                    const SolveControl& control = {}) const override;
  std::string name() const override { return "slsqp"; }
  const LocalOptions& options() const { return options_; }

 private:
  LocalOptions options_;
};

}  // namespace trajopt::optimise
