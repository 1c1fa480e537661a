#pragma once
// Ipopt (Wächter & Biegler 2006; Debian coinor-libipopt 3.11) behind the LocalSolver
// interface, with a limited-memory (L-BFGS) Hessian. Nothing is printed: Ipopt's journal goes
// into LocalResult::log at LocalOptions::log_level (0 = nothing captured).
//
// Debian's Ipopt 3.11 uses sequential MUMPS, which is not thread-safe (Ipopt itself only
// guards MUMPS with a mutex from 3.14 on, coin-or/Ipopt#733), so concurrent solves from
// several MBH chains are serialised by a process-wide mutex. Results do not depend on it;
// only wall time does.
#include "optimise/local_solver.hpp"

namespace trajopt::optimise {

class IpoptSolver final : public LocalSolver {
 public:
  explicit IpoptSolver(LocalOptions options = {}) : options_(options) {}
  LocalResult solve(const Problem& problem, std::vector<double> x0,
                    const SolveControl& control = {}) const override;
  std::string name() const override { return "ipopt"; }
  const LocalOptions& options() const { return options_; }

 private:
  LocalOptions options_;
};

}  // namespace trajopt::optimise
